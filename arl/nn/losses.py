"""The pre-training losses, as plain modules so they can be tested on their own."""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F


class WeightedL1(nn.Module):
    """Per-column weighted L1 averaged over the batch (action: steer, throttle, brake).

    ``sum_j w_j * mean_i |pred_ij - target_ij|``: with the paper's weights the steering
    error counts ten times the brake error.
    """

    def __init__(self, weights: list[float] | tuple[float, ...]):
        super().__init__()
        self.register_buffer("weights", torch.as_tensor(weights, dtype=torch.float32), persistent=False)

    def forward(self, pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        return ((pred - target).abs().mean(0) * self.weights).sum()


class BCLoss(nn.Module):
    """Behaviour cloning: weighted action L1 times (1 - speed_weight) plus speed L1."""

    def __init__(self, action_weights=(0.5, 0.45, 0.05), speed_weight: float = 0.05):
        super().__init__()
        self.action = WeightedL1(action_weights)
        self.speed_weight = speed_weight

    def forward(self, action_pred, action, speed_pred, speed) -> dict[str, torch.Tensor]:
        a = self.action(action_pred, action)
        s = (speed_pred.reshape(-1) - speed.reshape(-1)).abs().mean()
        return {"loss": (1 - self.speed_weight) * a + self.speed_weight * s, "action_l1": a, "speed_l1": s}


class ForwardLoss(nn.Module):
    """Forward model: L1 to the next state, regularised by the inverse model's loss.

    The inverse term is what keeps the trivial encoder z = 0 from being optimal.
    """

    def __init__(self, action_weights=(0.5, 0.45, 0.05), forward_weight: float = 0.5):
        super().__init__()
        self.inverse = WeightedL1(action_weights)
        self.forward_weight = forward_weight

    def forward(self, z_next_pred, z_next, action_pred, action) -> dict[str, torch.Tensor]:
        f = (z_next_pred - z_next).abs().mean()
        i = self.inverse(action_pred, action)
        return {"loss": self.forward_weight * f + (1 - self.forward_weight) * i,
                "forward_l1": f, "inverse_l1": i}


class SpatialInfoNCE(nn.Module):
    """InfoNCE with in-batch negatives at every spatial position, averaged over positions.

    ``anchors`` and ``candidates`` are [B, P, C]: at position p, anchor i must pick out
    candidate i among the B candidates at that position (ST-DIM's form; a global anchor
    is passed broadcast over P).
    """

    def forward(self, anchors: torch.Tensor, candidates: torch.Tensor) -> torch.Tensor:
        b, p, _ = anchors.shape
        logits = torch.einsum("ipc,jpc->pij", anchors, candidates)  # [P, B, B]
        target = torch.arange(b, device=anchors.device).expand(p, b)
        return F.cross_entropy(logits.reshape(p * b, b), target.reshape(-1))


class STDIMLoss(nn.Module):
    """ST-DIM: global(t+k)-local(t) plus local(t+k)-local(t) InfoNCE terms."""

    def __init__(self):
        super().__init__()
        self.nce = SpatialInfoNCE()

    def forward(self, global_tk, local_t, local_tk_proj) -> dict[str, torch.Tensor]:
        """``global_tk`` [B, C] (projected), ``local_t`` / ``local_tk_proj`` [B, P, C]."""
        gl = self.nce(global_tk.unsqueeze(1).expand_as(local_t), local_t)
        ll = self.nce(local_tk_proj, local_t)
        return {"loss": gl + ll, "global_local": gl, "local_local": ll}
