"""Per-town precomputation shared by every sensor that looks at the same town.

Three cameras and a bev see one StaticScene: its code rasters and static boxes are
built once per scene object (the cache holds it weakly, so a discarded town frees its
memory).
"""

from __future__ import annotations

import weakref
from dataclasses import replace

import numpy as np

from arl.sim.render import kernels
from arl.sim.render.boxes import Boxes, dynamic_boxes, static_boxes, to_ego
from arl.sim.render.ground import GroundRaster
from arl.sim.render.palette import Palette, palette_for
from arl.sim.scene import FrameState, StaticScene


class PreparedTown:
    def __init__(self, static: StaticScene):
        self.name = static.name
        self.palette: Palette = palette_for(static.style)
        self.ground = GroundRaster(static)
        self._bev_ground: dict[tuple[float, float], GroundRaster] = {}
        self._scene = replace(static)  # shares the arrays, keeps no link to the caller's object
        self.boxes: Boxes = static_boxes(static, self.palette)
        self.light_poles = np.asarray(static.light_poles, np.float64).reshape(-1, 4)
        self.n_lights = len(self.light_poles)
        self._last: tuple[bytes, Boxes] | None = None

    def bev_ground(self, cell: float, margin: float) -> GroundRaster:
        """Ground with building footprints, at about ``cell`` metres (thin lines kept)."""
        if (cell, margin) not in self._bev_ground:
            self._bev_ground[cell, margin] = GroundRaster(self._scene, with_buildings=True,
                                                          cell=cell, margin=margin)
        return self._bev_ground[cell, margin]

    def static_boxes(self, frame: FrameState) -> Boxes:
        """The static boxes with this frame's light states on the signal heads."""
        if self.n_lights == 0:
            return self.boxes
        state = np.asarray(frame.light_state).reshape(-1)
        if state.size != self.n_lights:
            raise ValueError(f"frame has {state.size} light states, town '{self.name}' "
                             f"has {self.n_lights} lights")
        m = self.boxes.m.copy()
        m[-self.n_lights:, 8] = state  # the kind column of the heads
        return Boxes(m)

    def ego_boxes(self, frame: FrameState, building_range: float, object_range: float) -> Boxes:
        """Boxes near the ego in its frame; the cameras of one frame share one result.

        The cache is keyed by the frame's content, not its identity, so a world that
        updates one FrameState in place still gets fresh boxes.
        """
        arrays = (frame.ego, frame.vehicles, frame.vehicle_kind, frame.vehicle_color,
                  frame.pedestrians, frame.pedestrian_color, frame.light_state)
        key = b"".join(np.ascontiguousarray(a).tobytes() for a in arrays)
        key += np.array([building_range, object_range]).tobytes()
        if self._last is None or self._last[0] != key:
            ego = np.asarray(frame.ego, np.float64)
            parts = ((self.static_boxes(frame), building_range), (dynamic_boxes(frame), object_range))
            if kernels.ready():
                boxes = _to_ego_compiled(parts, ego)
            else:
                boxes = Boxes.concat([to_ego(b, ego, reach) for b, reach in parts])
            self._last = (key, boxes)
        return self._last[1]


def _to_ego_compiled(parts, ego: np.ndarray) -> Boxes:
    """``Boxes.concat([to_ego(b, ego, reach) for b, reach in parts])`` by kernels.to_ego."""
    ex, ey, eyaw = float(ego[0]), float(ego[1]), float(ego[2])
    c, s = np.cos(eyaw), np.sin(eyaw)
    out = np.empty((sum(len(b) for b, _ in parts), 12))
    k = 0
    for b, reach in parts:
        k += kernels.to_ego(np.ascontiguousarray(b.m, np.float64), ex, ey, eyaw, float(c), float(s),
                            float(reach), out, k)
    return Boxes(out[:k])


_CACHE: dict[int, tuple[weakref.ref, PreparedTown]] = {}


def prepare(static: StaticScene) -> PreparedTown:
    hit = _CACHE.get(id(static))
    if hit is not None and hit[0]() is static:
        return hit[1]
    for key in [k for k, (ref, _) in _CACHE.items() if ref() is None]:
        del _CACHE[key]
    town = PreparedTown(static)
    _CACHE[id(static)] = (weakref.ref(static), town)
    return town
