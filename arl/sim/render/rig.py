"""The camera rig: ray geometry of a camera rigid to the ego, computed once per camera.

Because the camera never moves relative to the ego, everything that depends only on
the pixel (its ray, where that ray meets the flat ground, how far away that is, its
azimuth and slope) is fixed: a frame then only rotates these precomputed points into
the world. The ego frame is x forward, y left, z up (metres), the camera at ``mount``.

Objects are cast in a *virtual upright cylindrical* image (columns = azimuth, rows =
slope ``tan(elevation)``), where every vertical edge of a box is a column: there a box
covers one contiguous row span per column, found analytically. A precomputed
nearest-neighbour map then warps that image into the pitched camera.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraSpec:
    """The reference camera and what the dataset keeps of it.

    The original sensor is ``src_width`` x ``src_height`` with a horizontal ``fov_deg``;
    rows ``crop[0]:crop[1]`` are kept and resized to ``height`` x ``width``: the
    effective intrinsics follow from that (non-square pixels: fx != fy).
    """

    width: int = 200
    height: int = 88
    src_width: int = 800
    src_height: int = 600
    fov_deg: float = 100.0
    crop: tuple[int, int] = (65, 460)
    pitch_deg: float = -15.0
    yaw_deg: float = 0.0
    mount: tuple[float, float, float] = (2.0, 0.0, 1.4)

    @property
    def intrinsics(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy) of the cropped+resized image, in its own pixels."""
        f = 0.5 * self.src_width / np.tan(np.radians(self.fov_deg) / 2)
        sx = self.width / self.src_width
        sy = self.height / (self.crop[1] - self.crop[0])
        return f * sx, f * sy, 0.5 * self.src_width * sx, (0.5 * self.src_height - self.crop[0]) * sy


class CameraRig:
    """Per-pixel rays of one camera in the ego frame, and the virtual cylinder grid."""

    def __init__(self, spec: CameraSpec, oversample: float = 1.0, max_ground: float = 400.0):
        self.spec = spec
        h, w = spec.height, spec.width
        fx, fy, cx, cy = spec.intrinsics
        jj, ii = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
        right = ((jj - cx) / fx).ravel()
        down = ((ii - cy) / fy).ravel()
        p, a = np.radians(spec.pitch_deg), -np.radians(spec.yaw_deg)  # yaw > 0 looks right
        fwd = np.cos(p) + down * np.sin(p)
        up = np.sin(p) - down * np.cos(p)
        left = -right
        d = np.stack([fwd * np.cos(a) - left * np.sin(a), fwd * np.sin(a) + left * np.cos(a), up], 1)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        self.dirs = d
        self.origin = np.asarray(spec.mount, np.float64)
        cz = self.origin[2]

        ground = d[:, 2] < -1e-6
        t = np.where(ground, -cz / np.minimum(d[:, 2], -1e-6), 0.0)
        self.ground_pix = np.nonzero(ground)[0]
        tg = t[self.ground_pix]
        # float32: half the memory traffic of the per-frame rotation, ample for metres
        self.ground_x = (self.origin[0] + tg * d[self.ground_pix, 0]).astype(np.float32)
        self.ground_y = (self.origin[1] + tg * d[self.ground_pix, 1]).astype(np.float32)
        self.ground_dist = np.minimum(tg, max_ground)
        self.elevation = np.arcsin(np.clip(d[:, 2], -1, 1))

        horiz = np.hypot(d[:, 0], d[:, 1])
        self.azimuth = np.arctan2(d[:, 1], d[:, 0])
        self.slope = d[:, 2] / horiz
        self.secant = 1.0 / horiz  # 3-D distance per metre of horizontal distance

        # Virtual grid: columns uniform in tan(azimuth off the camera axis), as the
        # output's own columns are, rows uniform in slope; both at the output's density.
        self.axis = a
        self.half_fov = np.abs(self.azimuth - a).max()
        u = np.tan(self.azimuth - a)
        self.du = 1.0 / (fx * oversample)
        self.dk = 1.0 / (fy * oversample)
        self.u_left = u.max() + self.du
        self.k_top = self.slope.max() + self.dk
        self.vw = int(np.ceil((self.u_left - u.min() + self.du) / self.du))
        self.vh = int(np.ceil((self.k_top - self.slope.min() + self.dk) / self.dk))
        col_alpha = a + np.arctan(self.u_left - (np.arange(self.vw) + 0.5) * self.du)
        self.col_cos, self.col_sin = np.cos(col_alpha), np.sin(col_alpha)
        self.row_k = self.k_top - (np.arange(self.vh) + 0.5) * self.dk
        vc = np.clip(((self.u_left - u) / self.du).astype(np.int64), 0, self.vw - 1)
        vr = np.clip(((self.k_top - self.slope) / self.dk).astype(np.int64), 0, self.vh - 1)
        self.warp = (vr * self.vw + vc).astype(np.intp)

    def columns_of(self, alpha: np.ndarray) -> np.ndarray:
        """Fractional virtual column of ego-frame azimuths (within 89 deg of the axis)."""
        off = np.clip(alpha - self.axis, -1.55, 1.55)
        return (self.u_left - np.tan(off)) / self.du

    def project(self, points: np.ndarray) -> np.ndarray:
        """Ego-frame points [n, 3] -> (row, col) floats in the output image (nan behind)."""
        spec = self.spec
        fx, fy, cx, cy = spec.intrinsics
        q = np.asarray(points, np.float64).reshape(-1, 3) - self.origin
        a, p = self.axis, np.radians(spec.pitch_deg)
        fwd0 = np.cos(a) * q[:, 0] + np.sin(a) * q[:, 1]
        left = -np.sin(a) * q[:, 0] + np.cos(a) * q[:, 1]
        fwd = np.cos(p) * fwd0 + np.sin(p) * q[:, 2]  # undo the pitch
        down = np.sin(p) * fwd0 - np.cos(p) * q[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            rc = np.stack([cy + fy * down / fwd, cx - fx * left / fwd], 1)
        rc[fwd <= 0] = np.nan
        return rc - 0.5  # pixel (i, j) has its centre at (i + 0.5, j + 0.5)

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.spec.height, self.spec.width, 3
