"""ST-DIM: contrastive spatio-temporal InfoNCE, the paper's action-free baseline."""

from __future__ import annotations

from torch import nn

from arl.config import ConfigError
from arl.nn.losses import STDIMLoss
from arl.objectives.module import Objective


class STDIM(Objective):
    """ST-DIM: global z_{t+k} vs local maps of o_t, and local-local; in-batch negatives."""

    needs_pairs = True

    def __init__(self, encoder, stage: str | None = None, **optim):
        super().__init__(encoder, **optim)
        stages = encoder.stage_channels()
        self.stage = stage or next(reversed(stages))
        if self.stage not in stages:
            raise ConfigError(f"objective.stage: encoder has no stage '{self.stage}'; stages: {', '.join(stages)}")
        channels = stages[self.stage]
        self.global_proj = nn.Linear(encoder.out_dim, channels)
        self.local_proj = nn.Linear(channels, channels)
        self.loss = STDIMLoss()

    def _local_and_z(self, view):
        fmap = self.encoder.feature_maps(view["image"])
        z = self.encoder.join_measurements(self.encoder.pool(next(reversed(fmap.values()))),
                                           view["speed"], view["command"])
        return fmap[self.stage].flatten(2).transpose(1, 2), z  # [B, P, C], [B, D]

    def training_step(self, batch, batch_idx):
        local_t, _ = self._local_and_z(batch["t"])
        local_tk, z_tk = self._local_and_z(batch["tk"])
        losses = self.loss(self.global_proj(z_tk), local_t, self.local_proj(local_tk))
        return self.log_losses(losses, len(z_tk))

