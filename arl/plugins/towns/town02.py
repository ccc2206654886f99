"""ARL-Town02: the unseen test town, smaller and with its own look (style town02)."""

from __future__ import annotations

from arl.sim.road import TownSpec

TOWN02 = TownSpec(
    name="town02",
    xs=(0.0, 80.0, 160.0, 228.0),
    ys=(0.0, 74.0, 148.0, 217.0),
    removed=frozenset({((1, 1), (2, 1)), ((2, 2), (2, 3))}),
    style="town02",
    seed=2,
    traffic=(("empty", (0, 0)), ("regular", (15, 100)), ("dense", (70, 300))),
)


def town02() -> TownSpec:
    """New town: 1.5 km of two-way road on a 4 x 4 grid, different buildings and palette."""
    return TOWN02
