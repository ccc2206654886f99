"""What a town plugin returns: the grid a town is built from, its look and its traffic."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class TownSpec:
    """A grid town: column x's, row y's, and the grid edges left out.

    ``name`` is the town's registered name. ``removed`` holds edges as
    ``((i, j), (i2, j2))`` grid-index pairs. ``style`` is its look: the name of one of
    arl's palettes (``town01``, ``town02``) or a town's own
    :class:`arl.sim.render.palette.Palette`. ``traffic`` holds its presets as
    ``(name, (vehicles, walkers))`` pairs; arl-collect and the benchmark take any of
    them by name (the paper's tables drive ``empty``, ``regular`` and ``dense``). Every
    field is hashable (tuples, not lists): towns are cached by their spec.
    """

    name: str
    xs: tuple[float, ...]
    ys: tuple[float, ...]
    removed: frozenset = frozenset()
    style: Any = "town01"
    seed: int = 0
    traffic: tuple = (("empty", (0, 0)), ("regular", (20, 125)), ("dense", (100, 400)))

    def presets(self) -> dict[str, tuple[int, int]]:
        return dict(self.traffic)
