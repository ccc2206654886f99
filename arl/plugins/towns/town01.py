"""ARL-Town01: the training town, a 5 x 4 grid in the spirit of CARLA's Town01."""

from __future__ import annotations

from arl.sim.road import TownSpec

TOWN01 = TownSpec(
    name="town01",
    xs=(0.0, 107.0, 214.0, 326.0, 433.0),
    ys=(0.0, 102.0, 204.0, 305.0),
    # two interior links left out: they turn three 4-way junctions into T-junctions
    removed=frozenset({((1, 2), (2, 2)), ((3, 0), (3, 1))}),
    style="town01",
    seed=1,
    traffic=(("empty", (0, 0)), ("regular", (20, 125)), ("dense", (100, 400))),
)


def town01() -> TownSpec:
    """Training town: 2.9 km of two-way road, 15 signalised junctions (3 four-way), 4 curves."""
    return TOWN01
