"""Behaviour cloning: predict the expert's action (and speed) from one observation."""

from __future__ import annotations

from arl.nn.encoder import mlp
from arl.nn.losses import BCLoss
from arl.objectives.module import Objective, check_action_weights, check_share


class BehaviourCloning(Objective):
    """Behaviour cloning (BC): action from z_t, speed from the image features; weighted L1."""

    def __init__(self, encoder, action_weights=(0.5, 0.45, 0.05), speed_weight: float = 0.05,
                 dropout: float = 0.5, **optim):
        super().__init__(encoder, **optim)
        dropout = check_share("dropout", dropout)
        self.action_head = mlp(encoder.out_dim, 256, 256, 3, dropout_before_last=dropout)
        self.speed_head = mlp(encoder.image_dim, 256, 256, 1, dropout_before_last=dropout)
        self.loss = BCLoss(check_action_weights(action_weights), check_share("speed_weight", speed_weight))

    def training_step(self, batch, batch_idx):
        z, feat = self.encode_view(batch, return_image_features=True)
        losses = self.loss(self.action_head(z), batch["action"], self.speed_head(feat), batch["speed"])
        return self.log_losses(losses, len(z))
