"""One forward camera: ground and sky by table look-up, then boxes, then rain.

Order of work per frame: (1) rotate the fixed ground hit points into the town raster
and gather codes, one fancy index into the weather's table gives ground and sky;
(2) boxes within range are cast into the cylinder z-buffer and warped into the image;
(3) a precomputed rain overlay is blended in. Ground never occludes a box (everything
stands on the flat ground, the camera is above it), so no ground depth is needed.

Before the rain, a frame is a function of the weather, the ego's pose and the boxes in
range alone, so the camera keeps its last picture under that key: a car standing with
nothing moving in range (a learned car waiting in the empty town) gets it again, the
same bytes, without steps (1) and (2).
"""

from __future__ import annotations

import numpy as np

from arl.sim.render import kernels, rain
from arl.sim.render.atmosphere import N_CODES, SKY_CODE, distance_bins, elevation_bins, ground_table
from arl.sim.render.boxes import Boxes
from arl.sim.render.rig import CameraRig, CameraSpec
from arl.sim.render.columns import EMPTY, LOW, cast, pair_of
from arl.sim.render.pixels import pack, unpack
from arl.sim.render.surfaces import LEVELS, STRIPS, PairLook, pair_look, shade
from arl.sim.render.town import PreparedTown, prepare
from arl.sim.scene import FrameState, StaticScene
from arl.sim.weather import get_weather


class CameraView:
    def __init__(self, spec: CameraSpec, object_range: float = 60.0, building_range: float = 150.0,
                 oversample: float = 1.0, rain_seed: int = 0):
        self.spec = spec
        self.rig = CameraRig(spec, oversample)
        self.object_range = object_range
        self.building_range = building_range
        self.rain_seed = rain_seed
        self.town: PreparedTown | None = None
        self._sky_idx = elevation_bins(self.rig.elevation) * N_CODES + SKY_CODE
        self._ground_base = distance_bins(self.rig.ground_dist) * N_CODES
        self._looks: dict[str, tuple] = {}
        self._still: tuple[tuple, np.ndarray] | None = None  # (key, picture before the rain): module docstring
        # Without roll the ground rays are the rows below the horizon: one run of pixels
        # at the end, which the compiled pass relies on (None: not so, numpy path only).
        gp = self.rig.ground_pix
        n = self.rig.shape[0] * self.rig.shape[1]
        self._ground_start = n - gp.size if np.array_equal(gp, np.arange(n - gp.size, n)) else None

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.rig.shape

    def setup(self, static: StaticScene) -> None:
        self.town = prepare(static)
        self._looks, self._still = {}, None  # tables depend on the town's palette

    def forget(self) -> None:
        """Drop the kept picture, so that the next render draws (what a bench of drawing times)."""
        self._still = None

    def _look(self, weather: str):
        if weather not in self._looks:
            w = get_weather(weather)
            table = pack(ground_table(self.rig, w, self.town.palette))
            streaks = (rain.overlays(self.spec.height, self.spec.width, w.rain, self.rain_seed)
                       if w.rain > 0 else [])
            self._looks[weather] = (w, table, streaks)
        return self._looks[weather]

    def boxes(self, frame: FrameState) -> Boxes:
        return self.town.ego_boxes(frame, self.building_range, self.object_range)

    def render(self, frame: FrameState, weather: str) -> np.ndarray:
        if self.town is None:
            raise RuntimeError("call setup(static) before render()")
        w, table, streaks = self._look(weather)
        b = self.boxes(frame)
        compiled = self._ground_start is not None and kernels.ready()
        key = (compiled, weather, np.asarray(frame.ego).tobytes(), b.m.tobytes())
        if self._still is None or self._still[0] != key:
            draw = self._draw_compiled if compiled else self._draw
            self._still = (key, draw(frame, w, table, b))
        out = self._still[1].copy()
        if streaks:
            rain.apply_rgb(out, streaks[rain.pick(frame.time_s, self.rain_seed)])
        return out.reshape(self.shape)

    def _draw(self, frame: FrameState, w, table: np.ndarray, b: Boxes) -> np.ndarray:
        """The flat RGB picture before the rain, in numpy."""
        rig = self.rig
        idx = self._sky_idx.copy()
        codes = self.town.ground.lookup(frame.ego, rig.ground_x, rig.ground_y)
        idx[rig.ground_pix] = self._ground_base + codes
        img = table[idx]  # packed RGBA: a 1-D gather is several times faster than [N, 3]
        vbuf, pairs = cast(rig, b)
        keys = vbuf[rig.warp]
        pix = np.nonzero(keys != EMPTY)[0]
        if pix.size:
            img[pix] = shade(rig, pix, pair_of(keys[pix]), pairs, b, w, self.town.palette,
                             float(frame.ego[2]))
        return unpack(img).reshape(-1)

    def _draw_compiled(self, frame: FrameState, w, table: np.ndarray, b: Boxes) -> np.ndarray:
        """The same pixels as :meth:`_draw`, by kernels.compose."""
        rig, ground = self.rig, self.town.ground
        vbuf, pairs = cast(rig, b)
        look = (pair_look(rig, pairs, b, w, self.town.palette, float(frame.ego[2])) if len(pairs.box)
                else _empty_look())
        gc, gs, col0, row0 = ground.pose(frame.ego)
        out = np.empty(rig.warp.size * 3, np.uint8)
        kernels.compose(out, vbuf, rig.warp, EMPTY, LOW,
                        self._ground_start, rig.ground_x, rig.ground_y, gc, gs, col0, row0,
                        np.float32(ground.cols - 1), np.float32(ground.rows - 1), np.int32(ground.cols),
                        ground.codes, self._ground_base, self._sky_idx, table,
                        rig.slope, look.a, look.c0, look.zb, look.zt, look.near, look.scale, look.low,
                        look.strip, STRIPS, LEVELS, look.packed, look.n)
        return out


def _empty_look() -> PairLook:
    f = np.zeros(0)
    return PairLook(np.zeros(0, np.uint32), np.zeros(0, np.intp), f, f, f, f, f, f, np.zeros(0, bool))
