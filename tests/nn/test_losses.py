"""Losses against hand-written references on small tensors."""

import math

import pytest
import torch

from arl.nn.losses import BCLoss, ForwardLoss, SpatialInfoNCE, STDIMLoss, WeightedL1



@pytest.fixture(autouse=True)
def _seeded():
    """Each test draws its own tensors: the suite's order must not change them."""
    torch.manual_seed(0)


def test_weighted_l1_matches_loop():
    pred, target = torch.randn(5, 3), torch.randn(5, 3)
    w = [0.5, 0.45, 0.05]
    expected = sum(w[j] * sum(abs(float(pred[i, j] - target[i, j])) for i in range(5)) / 5 for j in range(3))
    assert math.isclose(float(WeightedL1(w)(pred, target)), expected, rel_tol=1e-6)


def test_bc_loss_weights_action_and_speed():
    a_pred, a = torch.tensor([[0.2, 0.5, 0.0]]), torch.tensor([[0.0, 0.4, 1.0]])
    s_pred, s = torch.tensor([[3.0]]), torch.tensor([2.0])
    out = BCLoss((0.5, 0.45, 0.05), 0.05)(a_pred, a, s_pred, s)
    action = 0.5 * 0.2 + 0.45 * 0.1 + 0.05 * 1.0
    assert math.isclose(float(out["action_l1"]), action, rel_tol=1e-6)
    assert math.isclose(float(out["loss"]), 0.95 * action + 0.05 * 1.0, rel_tol=1e-6)


def test_forward_loss_is_half_forward_half_inverse():
    z_pred, z = torch.zeros(2, 4), torch.ones(2, 4)
    a_pred, a = torch.zeros(2, 3), torch.tensor([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    out = ForwardLoss((0.5, 0.45, 0.05), 0.5)(z_pred, z, a_pred, a)
    assert math.isclose(float(out["forward_l1"]), 1.0)
    assert math.isclose(float(out["inverse_l1"]), 0.5)
    assert math.isclose(float(out["loss"]), 0.75)


def _nce_reference(anchors, candidates):
    b, p, _ = anchors.shape
    total = 0.0
    for pos in range(p):
        for i in range(b):
            scores = [float(anchors[i, pos] @ candidates[j, pos]) for j in range(b)]
            log_z = math.log(sum(math.exp(s) for s in scores))
            total += log_z - scores[i]
    return total / (b * p)


def test_spatial_infonce_matches_reference():
    anchors, candidates = torch.randn(4, 3, 5), torch.randn(4, 3, 5)
    assert math.isclose(float(SpatialInfoNCE()(anchors, candidates)), _nce_reference(anchors, candidates), rel_tol=1e-5)


def test_infonce_prefers_matching_pairs():
    x = torch.nn.functional.normalize(torch.randn(6, 2, 8), dim=-1) * 4  # the match scores highest
    matched = SpatialInfoNCE()(x, x)
    shuffled = SpatialInfoNCE()(x, x.roll(1, 0))
    assert matched < 0.1 < shuffled


def test_stdim_loss_sums_global_local_and_local_local():
    g, lt, ltk = torch.randn(4, 5), torch.randn(4, 3, 5), torch.randn(4, 3, 5)
    out = STDIMLoss()(g, lt, ltk)
    gl = _nce_reference(g.unsqueeze(1).expand(4, 3, 5), lt)
    ll = _nce_reference(ltk, lt)
    assert math.isclose(float(out["global_local"]), gl, rel_tol=1e-5)
    assert math.isclose(float(out["loss"]), gl + ll, rel_tol=1e-5)
