"""The peers' losses against hand-written references on small batches."""

import math

import pytest
import torch

from arl_peers.losses import ACOLoss, EgoMotionLoss, SetInfoNCE, close_steer


def _unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def _set_nce_reference(anchors, candidates, positives, temperature):
    """-mean_i mean_{p in P_i} log(exp(s_ip) / sum_j exp(s_ij)), s = cosine / T, by loops."""
    a = [_unit(r) for r in anchors.tolist()]
    c = [_unit(r) for r in candidates.tolist()]
    total = 0.0
    for i in range(len(a)):
        scores = [sum(x * y for x, y in zip(a[i], c[j])) / temperature for j in range(len(c))]
        log_z = math.log(sum(math.exp(s) for s in scores))
        pos = [j for j in range(len(c)) if positives[i][j]]
        total += sum(log_z - scores[j] for j in pos) / len(pos)
    return total / len(a)


def test_set_infonce_matches_loop():
    a, c = torch.randn(5, 4), torch.randn(5, 4)
    positives = (torch.rand(5, 5) < 0.4) | torch.eye(5, dtype=torch.bool)
    out = SetInfoNCE(0.3)(a, c, positives)
    assert math.isclose(float(out), _set_nce_reference(a, c, positives.tolist(), 0.3), rel_tol=1e-5)


def test_instance_term_of_orthonormal_views():
    """Each view matches only its partner: every row scores 1/T once and 0 three times."""
    e = torch.eye(4) * 3.0  # lengths do not matter: embeddings are normalised
    t = 0.5
    out = ACOLoss(temperature=t)(e, e, e, e, torch.tensor([-0.9, -0.3, 0.3, 0.9]))
    expected = math.log(math.exp(1 / t) + 3) - 1 / t
    assert math.isclose(float(out["instance"]), expected, rel_tol=1e-6)
    # steers 0.6 apart, threshold 0.08: the action term has the same single positive
    assert math.isclose(float(out["action"]), expected, rel_tol=1e-6)
    assert math.isclose(float(out["loss"]), 2 * expected, rel_tol=1e-6)


def test_action_term_of_two_steer_groups():
    """Views 0, 1 steer alike, as do 2, 3; the action embeddings of a group coincide.

    Each row: two positives at 1/T, two negatives at 0, so the action term is
    log(2 e^{1/T} + 2) - 1/T, while the instance term (its own embeddings orthogonal)
    keeps one positive.
    """
    t = 0.2
    steer = torch.tensor([0.0, 0.05, 0.5, 0.45])
    groups = torch.tensor([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
    out = ACOLoss(temperature=t, steer_threshold=0.08)(torch.eye(4), torch.eye(4), groups, groups, steer)
    assert math.isclose(float(out["action"]), math.log(2 * math.exp(1 / t) + 2) - 1 / t, rel_tol=1e-6)
    assert math.isclose(float(out["instance"]), math.log(math.exp(1 / t) + 3) - 1 / t, rel_tol=1e-6)
    assert float(out["action_positives"]) == 2.0


def test_action_term_pulls_close_steers_together():
    """Agreeing with the steer groups scores lower than cutting across them."""
    steer = torch.tensor([0.0, 0.01, 0.5, 0.51, -0.5, -0.49])
    by_group = torch.nn.functional.one_hot(torch.tensor([0, 0, 1, 1, 2, 2]), 3).float()
    across = by_group[[0, 2, 4, 1, 3, 5]]
    loss = ACOLoss(temperature=0.1)
    same = loss(by_group, by_group, by_group, by_group, steer)["action"]
    mixed = loss(by_group, by_group, across, across, steer)["action"]
    assert same < mixed


def test_aco_loss_is_symmetric_and_weighted():
    i1, i2, a1, a2 = (torch.randn(6, 5) for _ in range(4))
    steer = torch.tensor([0.0, 0.02, 0.3, 0.31, -0.2, 0.9])
    close = [[abs(float(s) - float(r)) < 0.05 for r in steer] for s in steer]
    eye = [[i == j for j in range(6)] for i in range(6)]
    out = ACOLoss(temperature=0.5, steer_threshold=0.05, instance_weight=0.3, action_weight=2.0)(i1, i2, a1, a2, steer)
    instance = 0.5 * (_set_nce_reference(i1, i2, eye, 0.5) + _set_nce_reference(i2, i1, eye, 0.5))
    action = 0.5 * (_set_nce_reference(a1, a2, close, 0.5) + _set_nce_reference(a2, a1, close, 0.5))
    assert math.isclose(float(out["instance"]), instance, rel_tol=1e-5)
    assert math.isclose(float(out["action"]), action, rel_tol=1e-5)
    assert math.isclose(float(out["loss"]), 0.3 * instance + 2.0 * action, rel_tol=1e-5)


def test_close_steer_is_a_strict_box():
    close = close_steer(torch.tensor([0.0, 0.08, 0.0799, -0.2]), 0.08)
    assert close.tolist() == [[True, False, True, False], [False, True, True, False],
                              [True, True, True, False], [False, False, False, True]]


@pytest.mark.parametrize("kwargs,needle", [({"temperature": 0.0}, "temperature"),
                                           ({"steer_threshold": -0.1}, "steer_threshold")])
def test_aco_loss_rejects_bad_parameters(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        ACOLoss(**kwargs)


def test_ego_motion_loss_weights_yaw_apart():
    pred = torch.tensor([[1.0, 0.0, 0.1], [2.0, 0.5, 0.0]])
    target = torch.tensor([[1.5, 0.0, 0.0], [2.0, 0.0, -0.1]])
    out = EgoMotionLoss(translation_weight=1.0, yaw_weight=10.0)(pred, target)
    dx, dy, dyaw = (0.5 + 0.0) / 2, (0.0 + 0.5) / 2, (0.1 + 0.1) / 2
    assert math.isclose(float(out["loss"]), dx + dy + 10 * dyaw, rel_tol=1e-6)
    assert math.isclose(float(out["translation_l1"]), (dx + dy) / 2, rel_tol=1e-6)
    assert math.isclose(float(out["yaw_l1"]), dyaw, rel_tol=1e-6)
