"""Per-camera, per-weather look-up tables: what one ground code or sky ray looks like.

The ground is flat and the camera rigid to the ego, so each ground pixel's distance and
grazing angle never change: lighting, wetness, sky reflection and haze are all folded
into a table ``[distance/elevation bin, code] -> RGB`` built once, and a frame costs a
single gather. Sky rays use the same table with their own code and elevation bins.
"""

from __future__ import annotations

import numpy as np

from arl.sim.render.rig import CameraRig
from arl.sim.render.ground import N_GROUND_CODES, N_VARIANTS, PUDDLE
from arl.sim.render.palette import Palette
from arl.sim.scene import GRASS, MATERIALS, ROAD
from arl.sim.weather import Weather

N_BINS = 48
SKY_CODE = N_GROUND_CODES
N_CODES = N_GROUND_CODES + 1
_D_MIN, _D_MAX = 1.0, 400.0
_E_MAX = 0.8  # rad: the sky gradient is done by then
_TONE = np.array([0.0, -0.035, 0.035, 0.0], np.float32)  # per variant


def distance_bins(dist: np.ndarray) -> np.ndarray:
    ratio = np.log(_D_MAX / _D_MIN) / N_BINS
    return np.clip(np.log(np.maximum(dist, _D_MIN) / _D_MIN) / ratio, 0, N_BINS - 1).astype(np.intp)


def _bin_distances() -> np.ndarray:
    ratio = np.log(_D_MAX / _D_MIN) / N_BINS
    return _D_MIN * np.exp((np.arange(N_BINS) + 0.5) * ratio)


def elevation_bins(elev: np.ndarray) -> np.ndarray:
    return np.clip(elev / _E_MAX * N_BINS, 0, N_BINS - 1).astype(np.intp)


def sky_colors(w: Weather, elev: np.ndarray) -> np.ndarray:
    t = np.clip(elev / _E_MAX, 0, 1)[:, None] ** 0.6
    return np.asarray(w.sky_horizon, np.float32) * (1 - t) + np.asarray(w.sky_zenith, np.float32) * t


def fog(w: Weather, dist: np.ndarray) -> np.ndarray:
    """Share of an object's own colour left after ``dist`` metres of air."""
    return np.exp(-dist / w.visibility)


def light_scale(w: Weather, cos_sun: np.ndarray | float) -> np.ndarray:
    return np.asarray(w.light, np.float32) * (w.ambient + w.direct * np.maximum(cos_sun, 0.0))


def ground_table(rig: CameraRig, w: Weather, palette: Palette) -> np.ndarray:
    """uint8 [N_BINS * N_CODES, 3], indexed by ``bin * N_CODES + code``."""
    dist = _bin_distances()
    sin_graze = np.clip(rig.origin[2] / dist, 0, 1)
    fresnel = 0.04 + 0.96 * (1 - sin_graze) ** 5
    horizon = np.asarray(w.sky_horizon, np.float32)
    lit = light_scale(w, np.sin(w.sun_elevation))
    table = np.zeros((N_BINS, N_CODES, 3), np.float32)
    for m in range(len(MATERIALS)):
        for v in range(N_VARIANTS):
            c = palette.ground_rgb()[m] * (1 + _TONE[v]) * lit
            c = np.broadcast_to(c, (N_BINS, 3))
            if m == GRASS:
                c = c * (1 - 0.2 * w.wetness)
            else:
                refl = w.wetness * 0.5 * fresnel
                if m == ROAD and v == PUDDLE:
                    refl = np.maximum(refl, w.puddles * (0.25 + 0.5 * fresnel))
                c = c * (1 - 0.35 * w.wetness)
                c = c * (1 - refl[:, None]) + horizon * refl[:, None]
            table[:, m * N_VARIANTS + v] = c
    f = fog(w, dist)[:, None, None]
    table = table * f + np.asarray(w.haze, np.float32) * (1 - f)
    table[:, SKY_CODE] = sky_colors(w, (np.arange(N_BINS) + 0.5) / N_BINS * _E_MAX)
    return np.clip(table, 0, 255).astype(np.uint8).reshape(-1, 3)
