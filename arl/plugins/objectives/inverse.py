"""Inverse model: which action took the car from o_t to o_{t+k}?"""

from __future__ import annotations

import torch

from arl.nn.encoder import mlp
from arl.nn.losses import WeightedL1
from arl.objectives.module import Objective, check_action_weights


class InverseModel(Objective):
    """Inverse dynamics: a_t from (z_t, z_{t+k}) through 1024->512->256->256->3; weighted L1."""

    needs_pairs = True

    def __init__(self, encoder, action_weights=(0.5, 0.45, 0.05), **optim):
        super().__init__(encoder, **optim)
        self.inverse_head = mlp(2 * encoder.out_dim, 512, 256, 256, 3)
        self.loss = WeightedL1(check_action_weights(action_weights))

    def training_step(self, batch, batch_idx):
        z_t, z_tk = self.encode_view(batch["t"]), self.encode_view(batch["tk"])
        l1 = self.loss(self.inverse_head(torch.cat([z_t, z_tk], 1)), batch["t"]["action"])
        return self.log_losses({"loss": l1}, len(z_t))
