"""What a town plugin returns: the grid a town is built from."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TownSpec:
    """A grid town: column x's, row y's, and the grid edges left out.

    ``removed`` holds edges as ``((i, j), (i2, j2))`` grid-index pairs. ``traffic``
    maps a preset name to (vehicles, walkers).
    """

    name: str
    xs: tuple[float, ...]
    ys: tuple[float, ...]
    removed: frozenset = frozenset()
    style: str = "town01"
    seed: int = 0
    traffic: tuple = (("empty", (0, 0)), ("regular", (20, 125)), ("dense", (100, 400)))

    def presets(self) -> dict[str, tuple[int, int]]:
        return dict(self.traffic)
