"""What every encoder is: image trunk + speed MLP + command MLP, joined to one vector.

The paper's encoder h_theta takes the whole observation (image, speed, command) and
outputs z_t. Objectives, probes and drivers only ever see this interface, so a new image
trunk (a plugin) is a subclass that provides ``trunk`` and nothing else.
"""

from __future__ import annotations

import torch
from torch import nn

from arl.config import ConfigError
from arl.words import COMMANDS

SPEED_SCALE = 12.0  # m/s; the original divided the forward speed by 12
DRY_RUN_SIZE = (88, 200)  # any image a trunk takes has the same channels per stage


def mlp(*sizes: int, dropout_before_last: float = 0.0) -> nn.Sequential:
    """Linear-ReLU stack; ``dropout_before_last`` as in the paper's action heads."""
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        last = i == len(sizes) - 2
        if last and dropout_before_last > 0:
            layers.append(nn.Dropout(dropout_before_last))
        layers.append(nn.Linear(a, b))
        if not last:
            layers.append(nn.ReLU(inplace=True))
    return nn.Sequential(*layers)


def check_size(key: str, value) -> int:
    """``encoder.<key>``, a layer's width: a whole number >= 1 (0 builds empty layers that
    fail only at the first forward pass, after the run folder is made)."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(f"encoder.{key}: must be a whole number >= 1, not {value!r}")
    return value


class Encoder(nn.Module):
    """Base of all encoders: subclasses set ``self.trunk`` (image -> [B, image_dim])."""

    out_dim = 512

    def __init__(self, image_dim: int, out_dim: int = 512, measurement_dim: int = 128):
        for key, value in (("out_dim", out_dim), ("measurement_dim", measurement_dim)):
            check_size(key, value)
        super().__init__()
        self.out_dim = out_dim
        self.image_dim = image_dim
        self.speed_mlp = mlp(1, measurement_dim, measurement_dim)
        self.command_mlp = mlp(len(COMMANDS), measurement_dim, measurement_dim)
        self.join = nn.Sequential(nn.Linear(image_dim + 2 * measurement_dim, out_dim), nn.ReLU(inplace=True))

    # --- the parts, so objectives can use image features alone (speed head, ST-DIM)
    def prepare(self, image: torch.Tensor) -> torch.Tensor:
        """uint8 [B,3,H,W] in 0..255 (as the loader yields) or float in [0,1] -> float."""
        if image.dtype == torch.uint8:
            image = image.float().div_(255.0)
        return image.contiguous(memory_format=torch.channels_last)

    def feature_maps(self, image: torch.Tensor) -> dict[str, torch.Tensor]:
        """Spatial maps by stage name; the last one is what ``image_features`` pools."""
        raise NotImplementedError

    @torch.no_grad()
    def stage_channels(self) -> dict[str, int]:
        """Channels per stage, found with a dry run that leaves batch-norm statistics alone."""
        was_training = self.training
        self.eval()
        try:
            maps = self.feature_maps(torch.zeros(1, 3, *DRY_RUN_SIZE))
        finally:
            self.train(was_training)
        return {name: m.shape[1] for name, m in maps.items()}

    def image_features(self, image: torch.Tensor) -> torch.Tensor:
        maps = self.feature_maps(image)
        return self.pool(next(reversed(maps.values())))

    @staticmethod
    def pool(fmap: torch.Tensor) -> torch.Tensor:
        return torch.flatten(nn.functional.adaptive_avg_pool2d(fmap, 1), 1)

    def join_measurements(self, image_feat: torch.Tensor, speed: torch.Tensor,
                          command: torch.Tensor) -> torch.Tensor:
        speed = speed.float().reshape(-1, 1) / SPEED_SCALE
        onehot = nn.functional.one_hot(command.long().reshape(-1), len(COMMANDS)).float()
        return self.join(torch.cat([image_feat, self.speed_mlp(speed), self.command_mlp(onehot)], 1))

    def forward(self, image: torch.Tensor, speed: torch.Tensor, command: torch.Tensor) -> torch.Tensor:
        return self.join_measurements(self.image_features(image), speed, command)

    def measurement_parameters_requires_grad_(self, requires_grad: bool) -> None:
        """The speed and command branches and the join, which ``image_features`` skips."""
        for part in (self.speed_mlp, self.command_mlp, self.join):
            part.requires_grad_(requires_grad)

    def encode(self, image, speed, command, return_image_features: bool = False):
        """z and, on request, the pooled image features, from one trunk pass."""
        feat = self.image_features(image)
        z = self.join_measurements(feat, speed, command)
        return (z, feat) if return_image_features else z
