"""The town's ground raster as the renderer reads it: material codes with texture.

Each cell holds ``material * N_VARIANTS + variant``: the variant is a blocky integer
hash of the cell (so asphalt and grass are not flat colours, which gives motion cues)
and, on road, a puddle flag that wet weathers turn into mirrors. A one-cell grass
border lets a lookup clip instead of testing bounds.
"""

from __future__ import annotations

import numpy as np

from arl.sim.scene import (CROSSWALK, GRASS, KERB, LANE_MARKING, MATERIALS, ROAD, SIDEWALK,
                           STOP_LINE, StaticScene)

N_VARIANTS = 4
PUDDLE = 3  # the variant of road cells inside a puddle
N_GROUND_CODES = len(MATERIALS) * N_VARIANTS
BUILDING_CODE = len(MATERIALS)  # the extra material of the bev raster
# When a map cell is coarser than the town raster, thin things must survive it.
_RANK = np.zeros(BUILDING_CODE + 1, np.uint8)
_RANK[[GRASS, BUILDING_CODE, SIDEWALK, ROAD, KERB, CROSSWALK, STOP_LINE, LANE_MARKING]] = range(8)


def _hash(r: np.ndarray, c: np.ndarray, salt: int) -> np.ndarray:
    h = (r.astype(np.uint32) * np.uint32(374761393)) ^ (c.astype(np.uint32) * np.uint32(668265263))
    h = (h + np.uint32(salt)) * np.uint32(2246822519)
    return h ^ (h >> np.uint32(15))


def _value_noise(r: np.ndarray, c: np.ndarray, cell: int, salt: int) -> np.ndarray:
    """Smooth noise in [0, 1) at cells (r, c): hashed lattice values, bilinearly blended."""
    fr, fc = r / cell, c / cell
    r0, c0 = np.floor(fr).astype(np.int64), np.floor(fc).astype(np.int64)
    tr, tc = fr - r0, fc - c0
    tr, tc = tr * tr * (3 - 2 * tr), tc * tc * (3 - 2 * tc)
    v = [(_hash(r0 + i, c0 + j, salt) >> np.uint32(8)).astype(np.float32) / 2**24
         for i in (0, 1) for j in (0, 1)]
    return (v[0] * (1 - tc) + v[1] * tc) * (1 - tr) + (v[2] * (1 - tc) + v[3] * tc) * tr


def _variants(g: np.ndarray, res: float) -> np.ndarray:
    rows, cols = g.shape
    r = np.arange(rows)[:, None]
    c = np.arange(cols)[None, :]
    b = max(1, int(round(0.6 / res)))
    variant = ((_hash(r // b, c // b, 17) >> np.uint32(7)) % np.uint32(3)).astype(np.uint8)
    rr, cc = np.nonzero(g == ROAD)  # puddles: blobs of smooth noise, on the road only
    wet = _value_noise(rr, cc, max(1, int(round(1.6 / res))), 91) > 0.78
    variant[rr[wet], cc[wet]] = PUDDLE
    return variant


class GroundRaster:
    """Padded code raster of a town plus the affine map from world metres to cells."""

    def __init__(self, static: StaticScene, with_buildings: bool = False, cell: float | None = None,
                 margin: float = 0.0):
        g = np.pad(np.asarray(static.ground, np.uint8), 1, constant_values=GRASS)
        self.rows, self.cols = g.shape
        self.res = float(static.res)
        self.x0 = float(static.x0) - self.res  # the padding shifts the origin by a cell
        self.y0 = float(static.y0) - self.res
        if with_buildings:
            self._stamp_buildings(g, static.buildings)
            factor = int(np.ceil(cell / self.res - 1e-6)) if cell else 1  # no cell skipped
            if factor > 1:
                g = self._coarsen(g, factor)
            pad = int(np.ceil(margin / self.res))  # grass around: no clamping near the edge
            g = np.pad(g, pad, constant_values=GRASS)
            self.rows, self.cols = g.shape
            self.x0, self.y0 = self.x0 - pad * self.res, self.y0 - pad * self.res
            self.margin = pad * self.res
            self.codes = g.ravel()
        else:
            self.margin = 0.0
            self.codes = (g * N_VARIANTS + _variants(g, self.res)).astype(np.uint8).ravel()

    def _coarsen(self, g: np.ndarray, f: int) -> np.ndarray:
        """Blocks of f x f cells, each the highest-ranked material inside it."""
        rows, cols = -(-self.rows // f) * f, -(-self.cols // f) * f
        g = np.pad(g, ((0, rows - self.rows), (0, cols - self.cols)), constant_values=GRASS)
        ranks = _RANK[g].reshape(rows // f, f, cols // f, f).max(axis=(1, 3))
        self.rows, self.cols, self.res = rows // f, cols // f, self.res * f
        return np.argsort(_RANK).astype(np.uint8)[ranks]

    def _stamp_buildings(self, g: np.ndarray, buildings: np.ndarray) -> None:
        for cx, cy, hl, hw, yaw, _h in np.asarray(buildings, np.float64):
            rad = np.hypot(hl, hw)
            c0, c1 = (np.array([cx - rad, cx + rad]) - self.x0) / self.res
            r0, r1 = (np.array([cy - rad, cy + rad]) - self.y0) / self.res
            c0, r0 = max(int(c0), 0), max(int(r0), 0)
            c1, r1 = min(int(c1) + 1, self.cols), min(int(r1) + 1, self.rows)
            if c0 >= c1 or r0 >= r1:
                continue
            x = self.x0 + (np.arange(c0, c1) + 0.5) * self.res - cx
            y = self.y0 + (np.arange(r0, r1) + 0.5) * self.res - cy
            lx = np.cos(yaw) * x[None, :] + np.sin(yaw) * y[:, None]
            ly = -np.sin(yaw) * x[None, :] + np.cos(yaw) * y[:, None]
            inside = (np.abs(lx) <= hl) & (np.abs(ly) <= hw)
            g[r0:r1, c0:c1][inside] = BUILDING_CODE

    def pose(self, ego: np.ndarray) -> tuple[np.float32, np.float32, np.float32, np.float32]:
        """float32 (cos, sin, col offset, row offset): the map of ego-frame points to cells,
        ``col = cos * px - sin * py + col offset``, ``row = sin * px + cos * py + row offset``."""
        x, y, yaw = float(ego[0]), float(ego[1]), float(ego[2])
        f = np.float32
        k = 1.0 / self.res
        return f(np.cos(yaw) / self.res), f(np.sin(yaw) / self.res), f((x - self.x0) * k), f((y - self.y0) * k)

    def lookup(self, ego: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        """Codes under ego-frame points (px forward, py left) for the ego pose."""
        c, s, col0, row0 = self.pose(ego)
        col = c * px - s * py
        col += col0
        row = s * px + c * py
        row += row0
        np.minimum(np.maximum(col, 0, out=col), self.cols - 1, out=col)
        np.minimum(np.maximum(row, 0, out=row), self.rows - 1, out=row)
        flat = row.astype(np.int32) * np.int32(self.cols) + col.astype(np.int32)
        return self.codes[flat]

    def lookup_grid(self, ego: np.ndarray, fwd: np.ndarray, left: np.ndarray) -> np.ndarray:
        """Codes under the ego-frame grid fwd[i] x left[j], flattened row-major.

        The rotation of a grid is separable (an outer sum of per-row and per-column
        terms), and within the grass margin no clamping is needed.
        """
        x, y, yaw = float(ego[0]), float(ego[1]), float(ego[2])
        c, s, k = np.cos(yaw) / self.res, np.sin(yaw) / self.res, 1.0 / self.res
        col = np.add.outer((c * fwd + (x - self.x0) * k).astype(np.float32), (-s * left).astype(np.float32))
        row = np.add.outer((s * fwd + (y - self.y0) * k).astype(np.float32), (c * left).astype(np.float32))
        reach = np.hypot(np.abs(fwd).max(), np.abs(left).max())
        x1, y1 = self.x0 + self.cols * self.res, self.y0 + self.rows * self.res
        if not (self.x0 + reach < x < x1 - reach and self.y0 + reach < y < y1 - reach):
            np.minimum(np.maximum(col, 0, out=col), self.cols - 1, out=col)
            np.minimum(np.maximum(row, 0, out=row), self.rows - 1, out=row)
        flat = row.astype(np.int32) * np.int32(self.cols) + col.astype(np.int32)
        return self.codes[flat.ravel()]
