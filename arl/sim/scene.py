"""What the simulator world hands its sensors: the contract between physics and pixels.

The world (towns, traffic, pedestrians, lights, the ego) and the sensors (cameras, bev)
are written and tested separately; they meet only through these two plain-array
records, in the town frame of docs/conventions.md (which also has every sign, unit and
camera mount). Arrays are numpy, one row per object, so that a renderer can vectorise
over objects and a world can fill them without Python loops.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from arl.config import ConfigError
from arl.words import NEW_WEATHERS, TRAFFIC, TRAIN_WEATHERS, WEATHER_SETS, WEATHERS  # noqa: F401  (re-exported)

# Ground materials of the top-down raster of a town.
GRASS, ROAD, LANE_MARKING, KERB, SIDEWALK, CROSSWALK, STOP_LINE = range(7)
MATERIALS = ("grass", "road", "lane_marking", "kerb", "sidewalk", "crosswalk", "stop_line")

# Traffic-light states.
GREEN, YELLOW, RED = 0, 1, 2

# Vehicle kinds (for sizes, colours and the vehicle-hazard label: all count as vehicles).
CAR, VAN, MOTORBIKE, BICYCLE = range(4)
VEHICLE_KINDS = ("car", "van", "motorbike", "bicycle")

def weather_set(weather, key: str = "weather", one: bool = False) -> tuple[str, ...]:
    """The weathers ``weather=`` asks for (a weather's name, a set's, or a list of names;
    ``one``: a weather's name only), or a one-line ConfigError naming ``key`` and the value."""
    if one:
        names = (weather,)
    elif isinstance(weather, str):
        names = WEATHER_SETS.get(weather, (weather,))
    else:
        names = tuple(weather) if isinstance(weather, Sequence) else (weather,)
    known = f"weathers: {', '.join(WEATHERS)}" + ("" if one else f" (or {', '.join(WEATHER_SETS)})")
    if not names:
        raise ConfigError(f"{key}: no weather given; {known}")
    for name in names:
        if name not in WEATHERS:
            raise ConfigError(f"{key}: unknown weather {name!r}; {known}")
    return tuple(names)


@dataclass
class StaticScene:
    """Everything of a town that never moves; built once per town.

    ``ground`` is a top-down raster of material ids (uint8, shape [rows, cols]); cell
    (r, c) covers x in [x0 + c*res, x0 + (c+1)*res) and y in [y0 + r*res, y0 + (r+1)*res),
    i.e. row 0 is the *southern* edge (y grows with the row index).
    ``buildings``: float32 [N, 6] = (cx, cy, half_length, half_width, yaw, height).
    ``building_style``: int32 [N], an index into the town's building palette.
    ``light_poles``: float32 [L, 4] = (x, y, facing_yaw, height): where each signal
    head stands and the direction its lamp faces (towards the traffic it controls).
    ``style``: the town's look, a palette's name (``"town01"``, ``"town02"``) or a
    town's own ``Palette`` (arl.sim.render.palette).
    """

    name: str
    ground: np.ndarray
    x0: float
    y0: float
    res: float
    buildings: np.ndarray
    building_style: np.ndarray
    light_poles: np.ndarray
    style: object = "town01"

    @property
    def extent(self) -> tuple[float, float, float, float]:
        rows, cols = self.ground.shape
        return self.x0, self.y0, self.x0 + cols * self.res, self.y0 + rows * self.res


@dataclass
class FrameState:
    """Everything that moves, at one simulator frame.

    ``ego``: float32 [5] = (x, y, yaw, speed, length) of the ego's centre.
    ``vehicles``: float32 [V, 6] = (x, y, yaw, length, width, height), the ego excluded.
    ``vehicle_kind`` int32 [V] (see VEHICLE_KINDS); ``vehicle_color`` uint8 [V, 3].
    ``pedestrians``: float32 [P, 3] = (x, y, yaw); ``pedestrian_color`` uint8 [P, 3].
    ``light_state``: int8 [L], one per row of ``StaticScene.light_poles``.
    ``time_s``: simulated time, so that rain streaks and the like can animate
    deterministically.
    """

    ego: np.ndarray
    vehicles: np.ndarray
    vehicle_kind: np.ndarray
    vehicle_color: np.ndarray
    pedestrians: np.ndarray
    pedestrian_color: np.ndarray
    light_state: np.ndarray
    time_s: float = 0.0
    extras: dict = field(default_factory=dict)

    @staticmethod
    def empty(ego=(0.0, 0.0, 0.0, 0.0, 4.5), n_lights: int = 0) -> "FrameState":
        return FrameState(
            ego=np.asarray(ego, dtype=np.float32),
            vehicles=np.zeros((0, 6), np.float32),
            vehicle_kind=np.zeros(0, np.int32),
            vehicle_color=np.zeros((0, 3), np.uint8),
            pedestrians=np.zeros((0, 3), np.float32),
            pedestrian_color=np.zeros((0, 3), np.uint8),
            light_state=np.zeros(n_lights, np.int8),
        )
