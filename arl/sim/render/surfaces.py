"""What the winning surface of each object pixel looks like.

Along one virtual column a box face is a vertical *strip*: its position ``s`` on the
face is fixed, so its texture is a function of height alone. Each (box, column) pair
therefore gets one strip from a small catalogue (wall, window column, car body with
glass and wheels, lamp column, pedestrian, ...) and four colour *slots* already lit by
the sun and hazed by its distance; a pixel then costs only a height, one strip look-up
and one packed-colour gather. Lit signal lamps and headlights are emissive (not sun
shaded) so that a red light stays red in every weather.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from arl.sim.render import kernels
from arl.sim.render.boxes import BUILDING, HEAD, PEDESTRIAN, VEHICLE, Boxes
from arl.sim.render.rig import CameraRig
from arl.sim.render.columns import Pairs
from arl.sim.render.palette import Palette
from arl.sim.render.pixels import clamp
from arl.sim.scene import BICYCLE, GREEN, MOTORBIKE, RED, VAN, YELLOW
from arl.sim.weather import Weather

LEVELS = 512  # strip resolution: 1/8 m for metric strips, 1/512 of the height otherwise
_METRIC = 8.0
_SIDE_NORMAL = np.array([0.0, np.pi, np.pi / 2, -np.pi / 2])
_LIT = {GREEN: (40, 255, 90), YELLOW: (255, 190, 20), RED: (255, 28, 18)}
_UNLIT = {GREEN: (20, 52, 30), YELLOW: (62, 50, 16), RED: (64, 16, 12)}
_SKIN, _HAIR, _DARK, _GLASS = (205, 165, 135), (52, 36, 26), (28, 28, 30), (44, 54, 66)
_HEADLIGHT, _TAIL = (245, 240, 215), (190, 20, 18)
LAMP_HALF = 0.11  # m: half size of a signal lamp


def _strip(metric: bool, bands) -> np.ndarray:
    """Slot per level; ``bands``: (lo, hi, slot) painted in order, later on top."""
    h = (np.arange(LEVELS) + 0.5) / (_METRIC if metric else LEVELS)
    out = np.zeros(LEVELS, np.uint8)
    for lo, hi, slot in bands:
        out[(h >= lo) & (h < hi)] = slot
    return out


def _windows() -> list:
    return [(3.0 * f + 0.9, 3.0 * f + 2.2, 1) for f in range(1, 22)]


_WHEELS, _CAR_GLASS, _VAN_GLASS = (0, 0.21, 2), (0.6, 0.93, 1), (0.55, 0.86, 1)
_HEAD_BAND, _TAIL_BAND = (0.3, 0.45, 3), (0.35, 0.5, 4)
_CATALOGUE = {
    "plain": _strip(True, []),
    "wall": _strip(True, [(0, 0.5, 2)]),
    "windows": _strip(True, [(0, 0.5, 2)] + _windows()),
    "car": _strip(False, [_WHEELS, _CAR_GLASS]),
    "van": _strip(False, [_WHEELS, _VAN_GLASS]),
    "pillar": _strip(False, [_WHEELS]),
    "two_wheeler": _strip(False, [(0, 0.45, 2), (0.85, 1.01, 3)]),
    "pedestrian": _strip(True, [(0, 0.85, 1), (1.52, 1.72, 2), (1.72, 9, 3)]),
    "lamps": _strip(False, [(0.8 - LAMP_HALF, 0.8 + LAMP_HALF, 1), (0.5 - LAMP_HALF, 0.5 + LAMP_HALF, 2),
                            (0.2 - LAMP_HALF, 0.2 + LAMP_HALF, 3)]),
}
for _body, _glass in (("car", _CAR_GLASS), ("van", _VAN_GLASS)):  # lamp columns: X, then X_glass
    for _lamp, _band in (("head", _HEAD_BAND), ("tail", _TAIL_BAND)):
        _CATALOGUE[f"{_body}_{_lamp}"] = _strip(False, [_WHEELS, _band])
        _CATALOGUE[f"{_body}_{_lamp}_glass"] = _strip(False, [_WHEELS, _band, _glass])
STRIP = {name: i for i, name in enumerate(_CATALOGUE)}
assert all(STRIP[f"{k}_glass"] == STRIP[k] + 1 for k in ("car_head", "car_tail", "van_head", "van_tail"))
STRIPS = np.concatenate(list(_CATALOGUE.values()))
_LAMP_SLOT = {RED: 1, YELLOW: 2, GREEN: 3}
N_SLOTS = 5
assert sorted(_LAMP_SLOT) == [0, 1, 2]
_LAMP_SLOTS = np.array([_LAMP_SLOT[s] for s in range(3)], np.int64)


def box_slots(b: Boxes, palette: Palette) -> tuple[np.ndarray, np.ndarray]:
    """Slot colours [slot, channel, box] and emissive slots [slot, box] of every box.

    Laid out with the box axis last so that operations run along the long axis (numpy
    is several times slower along a trailing axis of 3). Cached on the Boxes, which
    the cameras of one frame share.
    """
    cached = getattr(b, "_slots", None)
    if cached is not None:
        return cached
    if kernels.ready():
        slots, emissive = np.empty((N_SLOTS, 3, len(b)), np.float32), np.empty((N_SLOTS, len(b)), bool)
        consts = np.array([palette.window, _GLASS, _DARK, _HEADLIGHT, _TAIL, _SKIN, _HAIR,
                           *(_LIT[s] for s in range(3)), *(_UNLIT[s] for s in range(3))], np.float32)
        kernels.box_slots(b.cat, b.kind, b.color, consts, _LAMP_SLOTS, slots, emissive)
        b._slots = (slots, emissive)
        return b._slots
    cat, kind = b.cat, b.kind
    base = b.color.T.astype(np.float32)  # [3, n]
    slots = np.repeat(base[None], N_SLOTS, 0)
    emissive = np.zeros((N_SLOTS, len(b)), bool)

    def paint(slot, idx, rgb):
        slots[slot][:, idx] = np.asarray(rgb, np.float32).reshape(3, -1)

    i = np.nonzero(cat == BUILDING)[0]
    paint(1, i, palette.window)
    paint(2, i, base[:, i] * 0.72)
    i = np.nonzero(cat == VEHICLE)[0]
    two = (kind[i] == MOTORBIKE) | (kind[i] == BICYCLE)
    paint(1, i, _GLASS)
    paint(2, i, _DARK)
    paint(3, i[~two], _HEADLIGHT)
    emissive[3, i[~two]] = True
    paint(4, i, _TAIL)
    paint(3, i[kind[i] == BICYCLE], _SKIN)
    paint(3, i[kind[i] == MOTORBIKE], _DARK)
    i = np.nonzero(cat == PEDESTRIAN)[0]
    paint(1, i, base[:, i] * 0.35 + 22)
    paint(2, i, _SKIN)
    paint(3, i, _HAIR)
    i = np.nonzero(cat == HEAD)[0]
    for state, slot in _LAMP_SLOT.items():
        on = kind[i] == state
        paint(slot, i[~on], _UNLIT[state])
        paint(slot, i[on], _LIT[state])
        emissive[slot, i[on]] = True
    b._slots = (slots, emissive)
    return b._slots


def pair_strips(pairs: Pairs, b: Boxes) -> tuple[np.ndarray, np.ndarray]:
    """Per pair: which strip of the catalogue its column shows, and its height scale."""
    box, side, s, w = pairs.box, pairs.side, pairs.s, pairs.width
    cat, kind = b.cat[box], b.kind[box]
    strip = np.zeros(len(box), np.intp)
    scale = np.full(len(box), _METRIC)
    i = np.nonzero(cat == BUILDING)[0]
    sm = s[i] - np.floor(s[i] * (1 / 2.6)) * 2.6
    strip[i] = np.where((sm > 0.7) & (sm < 1.9), STRIP["windows"], STRIP["wall"])
    i = np.nonzero(cat == VEHICLE)[0]
    if i.size:
        kd, sd, si, wi = kind[i], side[i], s[i], w[i]
        van = kd == VAN
        lamp = (sd < 2) & ((si < 0.38) | (si > wi - 0.38))
        glass = (si > 0.12) & (si < wi - 0.12) & (~van | (sd < 2) | (si > wi - 1.4))
        body = np.where(van, STRIP["van"], STRIP["car"])
        plain = np.where(glass, body, STRIP["pillar"])
        head = np.where(van, STRIP["van_head"], STRIP["car_head"]) + glass  # "_glass" follows
        tail = np.where(van, STRIP["van_tail"], STRIP["car_tail"]) + glass
        st = np.where(lamp, np.where(sd == 0, head, tail), plain)
        two = (kd == MOTORBIKE) | (kd == BICYCLE)
        strip[i] = np.where(two, STRIP["two_wheeler"], st)
        scale[i] = (LEVELS - 1) / (b.zt[box[i]] - b.zb[box[i]])
    strip[cat == PEDESTRIAN] = STRIP["pedestrian"]
    i = np.nonzero((cat == HEAD) & (side == 0) & (np.abs(s - w / 2) < LAMP_HALF))[0]
    strip[i] = STRIP["lamps"]  # the lamp column of the face towards its traffic
    scale[i] = (LEVELS - 1) / (b.zt[box[i]] - b.zb[box[i]])
    return strip, scale


@dataclass
class PairLook:
    """Per pair, what shading one of its pixels needs: its lit and hazed slot colours
    (``packed[slot * n + pair]``, see arl.sim.render.pixels) and how a pixel's slope
    maps to a level of its strip (``strip``: the strip's offset in ``STRIPS``)."""

    packed: np.ndarray
    strip: np.ndarray
    a: np.ndarray  # level = slope * a - c0, except on the pairs marked ``low``
    c0: np.ndarray
    zb: np.ndarray  # bottom and top relative to the camera height
    zt: np.ndarray
    near: np.ndarray
    scale: np.ndarray
    low: np.ndarray  # a low box shows its roof (or a high one its underside) here

    @property
    def n(self) -> int:
        return len(self.near)


def pair_look(rig: CameraRig, pairs: Pairs, b: Boxes, w: Weather, palette: Palette, ego_yaw: float) -> PairLook:
    """The per-pair half of :func:`shade`."""
    if kernels.ready():
        return _pair_look_compiled(rig, pairs, b, w, palette, ego_yaw)
    cz = rig.origin[2]
    strip, scale = pair_strips(pairs, b)
    box_rgb, box_emissive = box_slots(b, palette)
    slots, emissive = box_rgb[:, :, pairs.box], box_emissive[:, pairs.box]
    near = pairs.near
    zb = b.zb[pairs.box] - cz
    zt = b.zt[pairs.box] - cz

    facing = b.yaw[pairs.box] + _SIDE_NORMAL[pairs.side] - (w.sun_azimuth - ego_yaw)
    sun = w.direct * np.cos(w.sun_elevation) * np.maximum(np.cos(facing), 0.0) + w.ambient
    # haze at the pair's mid height: within one column a span's distance varies little
    k_mid = clamp((zb + zt) / (2 * near), rig.row_k[-1], rig.row_k[0])
    f = np.exp(near * np.sqrt(1 + k_mid * k_mid) * (-1.0 / w.visibility)).astype(np.float32)
    lit = np.asarray(w.light, np.float32)[:, None] * (sun * f).astype(np.float32)  # [3, n]
    haze = np.asarray(w.haze, np.float32)[:, None] * (1 - f)
    out = np.where(emissive[:, None, :], slots * f, slots * lit) + haze
    c = clamp(out, 0, 255).astype(np.uint32)
    packed = (c[:, 0] | (c[:, 1] << 8) | (c[:, 2] << 16)).ravel()  # [slot * n + pair]
    low = (zt < 0) | (zb > 0)
    return PairLook(packed, (strip * LEVELS).astype(np.intp), near * scale, zb * scale, zb, zt, near,
                    scale, low)


assert (BUILDING, VEHICLE, PEDESTRIAN, HEAD) == (0, 1, 2, 4) and (VAN, MOTORBIKE, BICYCLE) == (1, 2, 3)
_STRIP_IDS = np.array([STRIP[k] for k in ("windows", "wall", "van", "car", "pillar", "van_head", "car_head", "van_tail",
                                          "car_tail", "two_wheeler", "pedestrian", "lamps")], np.int64)


def _pair_look_compiled(rig: CameraRig, pairs: Pairs, b: Boxes, w: Weather, palette: Palette,
                        ego_yaw: float) -> PairLook:
    """pair_look by kernels.pair_geometry and kernels.pair_colours, cos and exp in numpy."""
    n = len(pairs.box)
    box = pairs.box.astype(np.int64)
    strip, low = np.empty(n, np.intp), np.empty(n, bool)
    a, c0, zb, zt, scale, facing, haze_arg = (np.empty(n) for _ in range(7))
    kernels.pair_geometry(box, pairs.side.astype(np.int64), pairs.s, pairs.width, pairs.near, b.cat, b.kind, b.yaw,
                          b.zb, b.zt, float(rig.origin[2]), _SIDE_NORMAL, float(w.sun_azimuth - ego_yaw),
                          float(rig.row_k[-1]), float(rig.row_k[0]), -1.0 / w.visibility, _STRIP_IDS, LEVELS,
                          _METRIC, LAMP_HALF, strip, a, c0, zb, zt, scale, low, facing, haze_arg)
    f = np.exp(haze_arg).astype(np.float32)
    box_rgb, box_emissive = box_slots(b, palette)
    packed = np.empty(N_SLOTS * n, np.uint32)
    kernels.pair_colours(box, np.cos(facing), f, box_rgb, box_emissive,
                         float(w.direct * np.cos(w.sun_elevation)), float(w.ambient),
                         np.asarray(w.light, np.float32), np.asarray(w.haze, np.float32), packed)
    return PairLook(packed, strip, a, c0, zb, zt, pairs.near, scale, low)


def shade(rig: CameraRig, pix: np.ndarray, p: np.ndarray, pairs: Pairs, b: Boxes,
          w: Weather, palette: Palette, ego_yaw: float) -> np.ndarray:
    """Packed colours (see arl.sim.render.pixels) of covered pixels ``pix`` of pairs ``p``."""
    look = pair_look(rig, pairs, b, w, palette, ego_yaw)
    n, near, scale, zb, zt = look.n, look.near, look.scale, look.zb, look.zt
    k = rig.slope[pix]
    # level = (k * rho - zb) * scale with rho the pair's entry distance, except where a
    # low box shows its roof (or a high one its underside): there rho depends on k.
    level = k * look.a[p] - look.c0[p]
    if look.low.any():
        sel = np.nonzero(look.low[p])[0]
        q = p[sel]
        kl, rl = k[sel], near[q]
        with np.errstate(divide="ignore", invalid="ignore"):  # the unused branch may divide by 0
            rho = np.where(kl * rl > zt[q], zt[q] / kl, np.where(kl * rl < zb[q], zb[q] / kl, rl))
        level[sel] = (kl * rho - zb[q]) * scale[q]
    level = clamp(level.astype(np.intp), 0, LEVELS - 1)
    slot = STRIPS[look.strip[p] + level].astype(np.intp)
    return look.packed[slot * n + p]
