"""What all pre-training objectives share: an encoder to export, Adam, the LR halving.

Deliberately small: an objective is a LightningModule holding an encoder, its heads and
a loss module, and writes only its ``training_step``.
"""

from __future__ import annotations

import lightning as L
import torch

from arl.nn.encoder import Encoder


class Objective(L.LightningModule):
    """Base of the objectives: optimiser, schedule and the encoder export."""

    #: (t, t+k) pairs instead of single frames
    needs_pairs = False
    #: False for baselines that only export an encoder (no pre-training, ImageNet)
    trains = True

    def __init__(self, encoder: Encoder, lr: float = 2e-4, lr_milestones: tuple[int, ...] = (75_000,),
                 lr_gamma: float = 0.5, weight_decay: float = 0.0):
        super().__init__()
        self.encoder = encoder
        self.lr, self.lr_milestones, self.lr_gamma, self.weight_decay = lr, list(lr_milestones), lr_gamma, weight_decay

    def configure_optimizers(self):
        # Lightning calls this once the module is on its device; on a GPU the fused Adam
        # (the whole update in one kernel pass) is the fastest of torch's implementations
        opt = torch.optim.Adam(self.parameters(), lr=self.lr, weight_decay=self.weight_decay,
                               fused=self.device.type == "cuda" or None)
        sched = torch.optim.lr_scheduler.MultiStepLR(opt, milestones=self.lr_milestones, gamma=self.lr_gamma)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}

    def log_losses(self, losses: dict[str, torch.Tensor], batch_size: int) -> torch.Tensor:
        for name, value in losses.items():
            self.log(f"train/{name}", value.detach(), prog_bar=name == "loss", batch_size=batch_size)
        return losses["loss"]

    def encode_view(self, view: dict, return_image_features: bool = False):
        return self.encoder.encode(view["image"], view["speed"], view["command"], return_image_features)
