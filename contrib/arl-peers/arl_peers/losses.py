"""The peers' losses, as plain modules so that each can be checked against a reference.

ACO's two contrastive terms share one form, an InfoNCE whose positives are a set: with
the set {i} it is instance discrimination, with "every view whose steer is close to
mine" it is ACO's action-conditioned term. The ego-motion loss is arl's weighted L1 on
the car's motion.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from arl.api import WeightedL1


class SetInfoNCE(nn.Module):
    """InfoNCE over in-batch candidates with a set of positives per anchor.

    ``-mean_i mean_{j in P_i} log softmax_j(<a_i, c_j> / T)`` on L2-normalised
    embeddings. The softmax runs over all candidates, positives included, and the
    log-likelihood is averaged over each anchor's positives: the form of ACO's release
    (with the batch's candidates where it used a MoCo queue). ``positives`` [B, B] must
    hold at least one positive per row.
    """

    def __init__(self, temperature: float = 0.07):
        super().__init__()
        if temperature <= 0:
            raise ValueError(f"temperature: must be > 0, not {temperature}")
        self.temperature = temperature

    def forward(self, anchors: torch.Tensor, candidates: torch.Tensor, positives: torch.Tensor) -> torch.Tensor:
        logits = F.normalize(anchors, dim=1) @ F.normalize(candidates, dim=1).T / self.temperature
        log_p = F.log_softmax(logits, dim=1)
        positives = positives.to(log_p.dtype)
        return -((log_p * positives).sum(1) / positives.sum(1)).mean()


def close_steer(steer: torch.Tensor, threshold: float) -> torch.Tensor:
    """[B, B] True where two steers differ by less than ``threshold`` (a box kernel on the
    steer distance, ACO's rule; every view is its own positive)."""
    return (steer.reshape(-1, 1) - steer.reshape(1, -1)).abs() < threshold


class ACOLoss(nn.Module):
    """ACO: instance InfoNCE plus action-conditioned InfoNCE, weighted sum (1 + 1 in ACO).

    Both terms contrast view 1 against view 2 of the batch and view 2 against view 1
    (symmetric, so each image is an anchor once per view) and each has its own
    projection. Positives of the action term are the candidates whose steer differs
    from the anchor's by less than ``steer_threshold``.
    """

    def __init__(self, temperature: float = 0.07, steer_threshold: float = 0.08,
                 instance_weight: float = 1.0, action_weight: float = 1.0):
        super().__init__()
        if steer_threshold <= 0:
            raise ValueError(f"steer_threshold: must be > 0 (a view is its own positive), not {steer_threshold}")
        self.nce = SetInfoNCE(temperature)
        self.steer_threshold = steer_threshold
        self.instance_weight, self.action_weight = instance_weight, action_weight

    def forward(self, instance_1, instance_2, action_1, action_2, steer) -> dict[str, torch.Tensor]:
        """``instance_*`` / ``action_*`` [B, D]: the two views' projections; ``steer`` [B]."""
        same = torch.eye(len(steer), dtype=torch.bool, device=steer.device)
        close = close_steer(steer, self.steer_threshold)
        instance = 0.5 * (self.nce(instance_1, instance_2, same) + self.nce(instance_2, instance_1, same))
        action = 0.5 * (self.nce(action_1, action_2, close) + self.nce(action_2, action_1, close))
        return {"loss": self.instance_weight * instance + self.action_weight * action,
                "instance": instance, "action": action,
                "action_positives": close.float().sum(1).mean()}


class EgoMotionLoss(nn.Module):
    """L1 on the car's motion (dx, dy in metres, dyaw in radians), yaw weighted apart.

    ``yaw_weight`` converts radians to metres of error: PPGeo's photometric loss weighs
    a rotation against a translation by how far each moves the image, and at a scene
    depth of d metres a yaw error of e rad moves it as much as a sideways error of d*e m.
    """

    def __init__(self, translation_weight: float = 1.0, yaw_weight: float = 10.0):
        super().__init__()
        self.l1 = WeightedL1((translation_weight, translation_weight, yaw_weight))

    def forward(self, pred: torch.Tensor, target: torch.Tensor) -> dict[str, torch.Tensor]:
        error = (pred - target).abs().mean(0)
        return {"loss": self.l1(pred, target), "translation_l1": error[:2].mean(), "yaw_l1": error[2]}
