"""A 4-layer CNN with the encoder interface, for tests and CPU-scale experiments."""

from __future__ import annotations

import torch
from torch import nn

from arl.config import ConfigError
from arl.nn.encoder import Encoder, check_size


def _block(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride=2, padding=1, bias=False),
                         nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class TinyEncoder(Encoder):
    """Small 4-conv CNN (stages 1-4, stride 2 each), ~1,000 train images/s on 2 CPU cores.

    ``grid`` (rows, columns): the last map is averaged over each cell of this grid and the
    cells concatenated. (1, 1) is the global average of the paper's ResNet, which suits a
    deep network whose every unit sees the whole image; this one's units see 31 pixels,
    and the grid keeps where in the picture a feature is (a person on the road ahead, not
    on the pavement beside it). docs/results/encoder_sight.md measures what it buys.
    """

    def __init__(self, width: int = 16, out_dim: int = 512, measurement_dim: int = 128,
                 grid: tuple[int, int] | list[int] = (1, 1)):
        if len(grid) != 2 or any(isinstance(n, bool) or not isinstance(n, int) or n < 1 for n in grid):
            raise ConfigError(f"encoder.grid: must be [rows, columns] of whole numbers >= 1, not {list(grid)}")
        widths = tuple(check_size("width", width) * k for k in (1, 2, 4, 8))
        self.grid = (int(grid[0]), int(grid[1]))
        super().__init__(image_dim=widths[-1] * self.grid[0] * self.grid[1], out_dim=out_dim,
                         measurement_dim=measurement_dim)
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

    def pool(self, fmap: torch.Tensor) -> torch.Tensor:
        return torch.flatten(nn.functional.adaptive_avg_pool2d(fmap, self.grid), 1)
