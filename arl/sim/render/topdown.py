"""Ego-centred, ego-rotated top-down map: ground materials, buildings and actors.

A semantic picture, not a photograph: it ignores the weather, and actors have class
colours (vehicles, pedestrians, ego, light states) rather than their own, so that it
can serve as a dense target (the paper's affordances are all readable from it). The
ground is one gather of fixed ego-frame points, as in the cameras; actors are rotated
rectangles tested only over their own pixel window.
"""

from __future__ import annotations

import numpy as np

from arl.sim.render.columns import expand
from arl.sim.render.ground import BUILDING_CODE
from arl.sim.render.pixels import pack, unpack
from arl.sim.render.town import PreparedTown, prepare
from arl.sim.scene import GREEN, RED, YELLOW, FrameState, StaticScene

VEHICLE_RGB = (40, 110, 250)
PEDESTRIAN_RGB = (250, 60, 200)
EGO_RGB = (255, 255, 255)
LIGHT_RGB = {GREEN: (0, 230, 0), YELLOW: (250, 210, 0), RED: (255, 0, 0)}
PEDESTRIAN_HALF = 0.4
LIGHT_HALF = 0.6
_VEHICLE, _PEDESTRIAN, _EGO = pack(np.array([VEHICLE_RGB, PEDESTRIAN_RGB, EGO_RGB], np.uint8))
_LIGHTS = pack(np.array([LIGHT_RGB[k] for k in range(3)], np.uint8))


class TopDown:
    def __init__(self, size: int = 192, resolution: float = 0.25, ego_row: float | None = None):
        self.size, self.res = size, resolution
        self.ego_row = size / 2 if ego_row is None else ego_row  # image row of the ego centre
        self.fwd = (self.ego_row - np.arange(size) - 0.5) * resolution  # per row: forward is up
        self.left = (size / 2 - np.arange(size) - 0.5) * resolution  # per column: left is left
        self.town: PreparedTown | None = None
        self._table: np.ndarray | None = None
        self._ego_pix: dict[float, np.ndarray] = {}

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.size, self.size, 3

    def setup(self, static: StaticScene) -> None:
        self.town = prepare(static)
        reach = np.hypot(np.abs(self.fwd).max(), np.abs(self.left).max())
        self._ground = self.town.bev_ground(self.res, margin=reach + 1.0)
        pal = self.town.palette
        rgb = np.array(list(pal.ground) + [pal.bev_building], np.uint8)
        assert len(rgb) == BUILDING_CODE + 1
        self._table = pack(rgb)

    def _rects(self, x, y, yaw, hl, hw) -> tuple[np.ndarray, np.ndarray]:
        """Pixels of rotated rectangles (ego frame, metres): (flat pixel, rectangle index)."""
        r = self.res
        ci = self.ego_row - x / r  # continuous pixel coordinates of the centres
        cj = self.size / 2 - y / r
        rad = np.ceil(np.hypot(hl, hw) / r).astype(np.intp) + 1
        keep = np.nonzero((np.abs(ci - self.size / 2) < self.size / 2 + rad)
                          & (np.abs(cj - self.size / 2) < self.size / 2 + rad))[0]
        side = 2 * rad[keep] + 1
        owner, local = expand(side * side)
        o = keep[owner]
        row = np.floor(ci[o]).astype(np.intp) - rad[o] + local // side[owner]
        col = np.floor(cj[o]).astype(np.intp) - rad[o] + local % side[owner]
        ok = np.nonzero((row >= 0) & (row < self.size) & (col >= 0) & (col < self.size))[0]
        row, col, o = row[ok], col[ok], o[ok]
        dx = (self.ego_row - row - 0.5) * r - x[o]
        dy = (self.size / 2 - col - 0.5) * r - y[o]
        c, s = np.cos(yaw[o]), np.sin(yaw[o])
        inside = np.nonzero((np.abs(c * dx + s * dy) <= hl[o]) & (np.abs(c * dy - s * dx) <= hw[o]))[0]
        return (row * self.size + col)[inside], o[inside]

    def _ego(self, length: float) -> np.ndarray:
        if length not in self._ego_pix:
            z = np.zeros(1)
            self._ego_pix[length] = self._rects(z, z, z, np.array([length / 2]),
                                                np.array([0.21 * length]))[0]
        return self._ego_pix[length]

    def render(self, frame: FrameState, weather: str | None = None) -> np.ndarray:
        if self.town is None:
            raise RuntimeError("call setup(static) before render()")
        ego = np.asarray(frame.ego, np.float64)
        img = self._table[self._ground.lookup_grid(ego, self.fwd, self.left)]
        c, s = np.cos(ego[2]), np.sin(ego[2])
        v = np.asarray(frame.vehicles, np.float64).reshape(-1, 6)
        p = np.asarray(frame.pedestrians, np.float64).reshape(-1, 3)
        lp = self.town.light_poles
        nv, n_p, nl = len(v), len(p), len(lp)
        xy = np.concatenate([v[:, :2], p[:, :2], lp[:, :2]]) - ego[:2]
        yaw = np.concatenate([v[:, 2], p[:, 2], lp[:, 2]]) - ego[2]
        hl = np.concatenate([v[:, 3] / 2, np.full(n_p, PEDESTRIAN_HALF), np.full(nl, LIGHT_HALF)])
        hw = np.concatenate([v[:, 4] / 2, np.full(n_p, PEDESTRIAN_HALF), np.full(nl, LIGHT_HALF)])
        state = np.asarray(frame.light_state, np.intp).reshape(-1)
        color = np.concatenate([np.full(nv, _VEHICLE), np.full(n_p, _PEDESTRIAN), _LIGHTS[state]])
        pix, who = self._rects(c * xy[:, 0] + s * xy[:, 1], c * xy[:, 1] - s * xy[:, 0], yaw, hl, hw)
        img[pix] = color[who]  # later rows win where they overlap: lights over actors
        img[self._ego(float(ego[4]))] = _EGO
        return unpack(img).reshape(self.shape)
