"""A 4-layer CNN with the encoder interface, for tests and CPU-scale experiments."""

from __future__ import annotations

import torch
from torch import nn

from arl.nn.encoder import Encoder


def _block(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride=2, padding=1, bias=False),
                         nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class TinyEncoder(Encoder):
    """Small 4-conv CNN (stages 1-4, stride 2 each), ~1,000 train images/s on 2 CPU cores."""

    def __init__(self, width: int = 16, out_dim: int = 512, measurement_dim: int = 128):
        widths = (width, width * 2, width * 4, width * 8)
        super().__init__(image_dim=widths[-1], out_dim=out_dim, measurement_dim=measurement_dim)
        self.stages = nn.ModuleList()
        cin = 3
        for w in widths:
            self.stages.append(_block(cin, w))
            cin = w
        self.to(memory_format=torch.channels_last)

    def feature_maps(self, image: torch.Tensor) -> dict[str, torch.Tensor]:
        x = self.prepare(image)
        maps = {}
        for i, stage in enumerate(self.stages, 1):
            x = stage(x)
            maps[f"layer{i}"] = x
        return maps
