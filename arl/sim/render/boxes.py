"""Everything that stands on the ground, as upright boxes in the ego frame.

Buildings, light poles and signal heads, vehicles and pedestrians are all boxes with a
footprint, a yaw and a [bottom, top] height range: one vectorised caster draws them
all, and a per-category texture (windows, wheels, clothes, lamps) tells them apart.
The boxes live in one float matrix, one row per box, so that selecting, moving and
joining them are single numpy operations whatever the number of fields.
"""

from __future__ import annotations

import numpy as np

from arl.sim.render.palette import Palette
from arl.sim.scene import FrameState, StaticScene

BUILDING, VEHICLE, PEDESTRIAN, POLE, HEAD = range(5)
PEDESTRIAN_SIZE = (0.36, 0.5, 1.8)  # depth, shoulder width, height (m)
HEAD_SIZE = (0.3, 0.36, 1.0)  # depth, width, height of a signal head (m)
_FIELDS = ("x", "y", "yaw", "hl", "hw", "zb", "zt", "cat", "kind")  # then r, g, b


class Boxes:
    """Rows of (x, y, yaw, half length, half width, bottom, top, category, kind, r, g, b).

    ``kind`` is the vehicle kind or a signal head's light state (else 0); x, y, yaw are
    in whichever frame the caller chose (world or ego).
    """

    def __init__(self, m: np.ndarray):
        self.m = m

    def __len__(self) -> int:
        return len(self.m)

    @property
    def color(self) -> np.ndarray:
        return self.m[:, 9:12]

    @staticmethod
    def make(x, y, yaw, hl, hw, zb, zt, cat, kind, color) -> "Boxes":
        n = len(x)
        m = np.empty((n, 12))
        for i, v in enumerate((x, y, yaw, hl, hw, zb, zt, cat, kind)):
            m[:, i] = v
        m[:, 9:12] = np.asarray(color, np.float64).reshape(-1, 3) if n else 0
        return Boxes(m)

    @staticmethod
    def concat(parts: list["Boxes"]) -> "Boxes":
        return Boxes(np.concatenate([p.m for p in parts]))


for _i, _name in enumerate(_FIELDS):
    setattr(Boxes, _name, property(lambda self, i=_i: self.m[:, i]))


def static_boxes(static: StaticScene, palette: Palette) -> Boxes:
    """Buildings, then one pole and one head per light (heads last, in light order)."""
    b = np.asarray(static.buildings, np.float64).reshape(-1, 6)
    style = np.asarray(static.building_style, np.int64).reshape(-1)
    facades = palette.building_rgb()
    houses = Boxes.make(b[:, 0], b[:, 1], b[:, 4], b[:, 2], b[:, 3], 0.0, b[:, 5], BUILDING, style,
                        facades[style % len(facades)])
    lp = np.asarray(static.light_poles, np.float64).reshape(-1, 4)
    hx, hy, facing, height = lp.T
    n = len(lp)
    poles = Boxes.make(hx, hy, facing, 0.08, 0.08, 0.0, height + 0.6, POLE, 0,
                       np.tile(palette.pole, (n, 1)))
    d, w, h = HEAD_SIZE
    off = 0.08 + d / 2  # the head hangs in front of its pole, towards its traffic
    heads = Boxes.make(hx + off * np.cos(facing), hy + off * np.sin(facing), facing, d / 2, w / 2,
                       height - h / 2, height + h / 2, HEAD, 0, np.tile(palette.housing, (n, 1)))
    return Boxes.concat([houses, poles, heads])


def dynamic_boxes(frame: FrameState) -> Boxes:
    v = np.asarray(frame.vehicles, np.float64).reshape(-1, 6)
    cars = Boxes.make(v[:, 0], v[:, 1], v[:, 2], v[:, 3] / 2, v[:, 4] / 2, 0.0, v[:, 5], VEHICLE,
                      np.asarray(frame.vehicle_kind).reshape(-1), frame.vehicle_color)
    p = np.asarray(frame.pedestrians, np.float64).reshape(-1, 3)
    d, w, h = PEDESTRIAN_SIZE
    people = Boxes.make(p[:, 0], p[:, 1], p[:, 2], d / 2, w / 2, 0.0, h, PEDESTRIAN, 0,
                        frame.pedestrian_color)
    return Boxes.concat([cars, people])


def to_ego(boxes: Boxes, ego: np.ndarray, max_range: float) -> Boxes:
    """The boxes within ``max_range`` of the ego (plus their size), in the ego frame."""
    ex, ey, eyaw = float(ego[0]), float(ego[1]), float(ego[2])
    m = boxes.m
    dx, dy = m[:, 0] - ex, m[:, 1] - ey
    reach = max_range + m[:, 3] + m[:, 4]
    near = np.nonzero(dx * dx + dy * dy < reach * reach)[0]
    out = m[near]
    dx, dy = dx[near], dy[near]
    c, s = np.cos(eyaw), np.sin(eyaw)
    out[:, 0] = c * dx + s * dy
    out[:, 1] = c * dy - s * dx
    out[:, 2] -= eyaw
    return Boxes(out)
