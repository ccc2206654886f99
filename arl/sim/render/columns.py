"""Cast upright boxes into a camera's virtual cylinder image, with a z-buffer.

In the cylinder image (columns = azimuth, rows = slope) a vertical box is, in each
column, one ray-rectangle intersection in the ground plane and then one contiguous row
span: the work is per (box, column), not per pixel. Spans are expanded to pixels and
resolved with a single ``np.minimum.at`` on ``entry distance << 32 | pair``: the nearest
surface wins and equal depths resolve to the lower pair index, so the result never
depends on the order numpy happens to process things in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from arl.sim.render import kernels
from arl.sim.render.boxes import Boxes
from arl.sim.render.rig import CameraRig
from arl.sim.render.pixels import clamp

EMPTY = np.iinfo(np.int64).max
LOW = np.int64(0xFFFFFFFF)
_DEPTH_SCALE = 64.0  # depth quantum: 1/64 m


@dataclass
class Pairs:
    """Per (box, column) intersection: what the later per-pixel shading needs."""

    box: np.ndarray
    near: np.ndarray  # horizontal distance where the ray enters the footprint
    side: np.ndarray  # footprint side it enters by: 0 +x, 1 -x, 2 +y, 3 -y (box frame)
    s: np.ndarray  # position along that side, metres from its start
    width: np.ndarray  # length of that side


def expand(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(owner, index within owner) for ``counts[i]`` consecutive items per owner."""
    owner = np.repeat(np.arange(len(counts)), counts)
    starts = np.cumsum(counts) - counts
    return owner, np.arange(owner.size) - starts[owner]


def _bearings(b: Boxes, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per box, seen from ``origin``: inside its bounding circle, the circle's angular
    half width, its bearing. Cameras on one mount (the paper's three) share them: they
    are kept on the Boxes, which the cameras of one frame share."""
    cache = b.__dict__.setdefault("_bearings", {})
    key = (float(origin[0]), float(origin[1]))
    if key not in cache:
        px, py = b.x - origin[0], b.y - origin[1]
        r = np.hypot(b.hl, b.hw)
        d = np.hypot(px, py)
        cache[key] = (d <= r, np.arcsin(np.minimum(r / np.maximum(d, 1e-9), 1.0)), np.arctan2(py, px))
    return cache[key]


def _yaw_cos_sin(b: Boxes) -> tuple[np.ndarray, np.ndarray]:
    if "_yaw_cos_sin" not in b.__dict__:
        b._yaw_cos_sin = (np.cos(b.yaw), np.sin(b.yaw))
    return b._yaw_cos_sin


def _column_ranges(rig: CameraRig, b: Boxes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boxes whose bounding circle the camera sees, and the virtual columns it spans.

    The circle over-covers long boxes by a few columns; the per-column ray test then
    rejects those, which costs less than finding each box's exact angular extent.
    """
    within, half, bearing = _bearings(b, rig.origin)
    off = bearing - rig.axis
    off -= np.round(off * (0.5 / np.pi)) * (2 * np.pi)
    seen = np.nonzero((np.abs(off) - half < rig.half_fov) | within)[0]
    off, half, within = off[seen] + rig.axis, half[seen], within[seen]
    c0 = np.where(within, 0, np.floor(rig.columns_of(off + half)))
    c1 = np.where(within, rig.vw, np.ceil(rig.columns_of(off - half)))
    return seen, clamp(c0, 0, rig.vw).astype(np.intp), clamp(c1, 0, rig.vw).astype(np.intp)


def cast(rig: CameraRig, b: Boxes, near: float = 0.3) -> tuple[np.ndarray, Pairs]:
    """The virtual image of keys (EMPTY where nothing) and the pairs the keys point to.

    Boxes are ordered per column by where the ray enters their footprint: for boxes
    that do not interpenetrate this is exact even where a low box shows its roof.
    """
    vbuf = np.full(rig.vh * rig.vw, EMPTY, np.int64)
    seen, c0, c1 = _column_ranges(rig, b)
    if len(seen) == 0:
        return vbuf, Pairs(*(np.zeros(0, np.intp),) * 5)
    count = np.maximum(c1 - c0, 0)
    if kernels.ready():
        return vbuf, _cast_compiled(rig, b, seen, c0, c1, int(count.sum()), near, vbuf)
    box, k = expand(count)
    box, c0 = seen[box], np.repeat(c0, count)
    col = c0 + k

    cb, sb = np.cos(b.yaw)[box], np.sin(b.yaw)[box]
    rx, ry = rig.origin[0] - b.x[box], rig.origin[1] - b.y[box]
    ox, oy = cb * rx + sb * ry, sb * -rx + cb * ry
    ac, asn = rig.col_cos[col], rig.col_sin[col]
    dx, dy = cb * ac + sb * asn, cb * asn - sb * ac
    dx[np.abs(dx) < 1e-9] = 1e-9
    dy[np.abs(dy) < 1e-9] = 1e-9
    hl, hw = b.hl[box], b.hw[box]
    tx1, tx2 = (-hl - ox) / dx, (hl - ox) / dx
    ty1, ty2 = (-hw - oy) / dy, (hw - oy) / dy
    txn, tyn = np.minimum(tx1, tx2), np.minimum(ty1, ty2)
    t_in = np.maximum(txn, tyn)
    t_out = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
    a = np.maximum(t_in, near)
    t_far = np.maximum(t_out, a)

    cz = rig.origin[2]
    zb, zt = b.zb[box] - cz, b.zt[box] - cz
    k_lo = np.minimum(zb / a, zb / t_far)
    k_hi = np.maximum(zt / a, zt / t_far)
    r0 = clamp(np.ceil((rig.k_top - k_hi) / rig.dk - 0.5), 0, rig.vh).astype(np.intp)
    r1 = clamp(np.floor((rig.k_top - k_lo) / rig.dk - 0.5), -1, rig.vh - 1).astype(np.intp)
    hit = np.nonzero((t_in < t_out) & (t_out > near) & (r1 >= r0))[0]

    dx, dy, ox, oy, hl, hw, t_in = dx[hit], dy[hit], ox[hit], oy[hit], hl[hit], hw[hit], t_in[hit]
    xside = (txn >= tyn)[hit]
    side = np.where(xside, (dx > 0).astype(np.intp), 2 + (dy > 0))
    s = np.where(xside, oy + t_in * dy + hw, ox + t_in * dx + hl)
    width = 2 * np.where(xside, hw, hl)
    pairs = Pairs(box[hit], a[hit], side, s, width)

    n = r1[hit] - r0[hit] + 1
    base = r0[hit] * rig.vw + col[hit]
    starts = np.cumsum(n) - n
    flat = np.repeat(base - starts * rig.vw, n) + np.arange(n.sum()) * rig.vw
    key = ((pairs.near * _DEPTH_SCALE).astype(np.int64) << 32) | np.arange(len(hit))
    np.minimum.at(vbuf, flat, np.repeat(key, n))
    return vbuf, pairs


def _cast_compiled(rig: CameraRig, b: Boxes, seen, c0, c1, total: int, near: float, vbuf) -> Pairs:
    """The per-pair pass of :func:`cast` in kernels.cast (the same pairs, keys and z-buffer)."""
    box, side = np.empty(total, np.intp), np.empty(total, np.intp)
    a, s, width = np.empty(total), np.empty(total), np.empty(total)
    cos_yaw, sin_yaw = _yaw_cos_sin(b)
    m = kernels.cast(seen.astype(np.int64), c0.astype(np.int64), c1.astype(np.int64), b.x, b.y, cos_yaw,
                     sin_yaw, b.hl, b.hw, b.zb, b.zt, float(rig.origin[0]), float(rig.origin[1]),
                     float(rig.origin[2]), rig.col_cos, rig.col_sin, float(rig.k_top), float(rig.dk),
                     float(rig.vh), int(rig.vw), float(near), _DEPTH_SCALE, vbuf, box, a, side, s, width)
    return Pairs(box[:m], a[:m], side[:m], s[:m], width[:m])


def pair_of(keys: np.ndarray) -> np.ndarray:
    return keys & LOW
