"""Forward model: predict z_{t+k} from z_t and a_t, regularised by the inverse model."""

from __future__ import annotations

import torch

from arl.nn.encoder import mlp
from arl.nn.losses import ForwardLoss
from arl.objectives.module import Objective, check_action_weights, check_share


class ForwardModel(Objective):
    """Forward dynamics: z_{t+k} from (z_t, MLP(a_t)), 0.5 L1 + 0.5 inverse-model loss.

    ``stop_target_grad`` (default on): the target z_{t+k} is detached, so the encoder
    is moved only to make z_t predictive and cannot lower the forward loss by pulling
    the target towards the prediction (which, with the inverse term as the only brake,
    shrinks the representation). Set it off to let gradients flow into both sides.
    """

    needs_pairs = True

    def __init__(self, encoder, action_weights=(0.5, 0.45, 0.05), forward_weight: float = 0.5,
                 stop_target_grad: bool = True, **optim):
        super().__init__(encoder, **optim)
        d = encoder.out_dim
        self.action_mlp = mlp(3, 512, 256, d)
        self.forward_head = mlp(2 * d, d)
        self.inverse_head = mlp(2 * d, 512, 256, 256, 3)
        self.loss = ForwardLoss(check_action_weights(action_weights), check_share("forward_weight", forward_weight))
        self.stop_target_grad = stop_target_grad

    def training_step(self, batch, batch_idx):
        action = batch["t"]["action"]
        z_t, z_tk = self.encode_view(batch["t"]), self.encode_view(batch["tk"])
        target = z_tk.detach() if self.stop_target_grad else z_tk
        z_pred = self.forward_head(torch.cat([z_t, self.action_mlp(action)], 1))
        a_pred = self.inverse_head(torch.cat([z_t, z_tk], 1))
        return self.log_losses(self.loss(z_pred, target, a_pred, action), len(z_t))
