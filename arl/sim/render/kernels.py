"""Compiled per-pixel passes of a camera render, when numba is installed.

A camera frame is a few hundred (box, column) pairs and under 20,000 pixels: in numpy
its per-pixel passes (rotate the ground points, gather the ground and sky, warp the
cylinder image, shade the object pixels, unpack to RGB bytes) and its per (box,
column) passes are a hundred-odd calls on small arrays, whose fixed cost is most of
the time. Here they are a few loops: the boxes' slot colours (once per frame), the
ray-box test with the z-buffer fill, the strips and lit colours of the pairs, and one
pass over the output pixels that writes the RGB bytes.

The kernels do the same IEEE arithmetic as the numpy path, in the same order and
precision (float32 for the ground rotation, float64 for the strip levels; no fast
math, so no reassociation and no fused multiply-add), and every transcendental
function stays in numpy: the pixels are byte-identical to the numpy path's
(``tests/sim/render/test_pixels.py`` compares both on every weather). Without numba,
or with ``ARL_RENDER_NUMBA=0``, :data:`AVAILABLE` is False and the numpy path runs.
"""

from __future__ import annotations

import os
from importlib.util import find_spec

import numpy as np

from arl.compiled import compiled, try_numba

# numba is imported, and the kernels compiled (or loaded from numba's cache), on the
# first render that uses them: importing the renderer stays as cheap as without it
AVAILABLE = find_spec("numba") is not None and os.environ.get("ARL_RENDER_NUMBA", "1") != "0"
_I64_MIN = np.iinfo(np.int64).min
_LIMIT = 9.2e18  # float64s beyond this (and NaN) become int64's minimum in numpy's astype


_imported = False


def ready() -> bool:
    """:data:`AVAILABLE`, once numba has imported (a numba that does not, say one too old
    for this numpy, turns the kernels off with a warning: the numpy path draws the same)."""
    global AVAILABLE, _imported
    if AVAILABLE and not _imported:
        AVAILABLE, _imported = try_numba(), True
    return AVAILABLE


def _cast(seen, c0, c1, bx, by, cos_yaw, sin_yaw, bhl, bhw, bzb, bzt, ox0, oy0, cz,
          col_cos, col_sin, k_top, dk, vh, vw, near, depth_scale, vbuf,
          out_box, out_near, out_side, out_s, out_width):
    """columns.cast's per (box, column) pass and z-buffer fill; the number of pairs hit.

    Pairs come box by box (in ``seen`` order), column by column, as in numpy."""
    m = 0
    for j in range(seen.size):
        bi = seen[j]
        cb, sb = cos_yaw[bi], sin_yaw[bi]
        rx, ry = ox0 - bx[bi], oy0 - by[bi]
        ox, oy = cb * rx + sb * ry, sb * -rx + cb * ry
        hl, hw = bhl[bi], bhw[bi]
        zb, zt = bzb[bi] - cz, bzt[bi] - cz
        for col in range(c0[j], c1[j]):
            ac, asn = col_cos[col], col_sin[col]
            dx, dy = cb * ac + sb * asn, cb * asn - sb * ac
            if abs(dx) < 1e-9:
                dx = 1e-9
            if abs(dy) < 1e-9:
                dy = 1e-9
            tx1, tx2 = (-hl - ox) / dx, (hl - ox) / dx
            ty1, ty2 = (-hw - oy) / dy, (hw - oy) / dy
            txn, tyn = min(tx1, tx2), min(ty1, ty2)
            t_in = max(txn, tyn)
            t_out = min(max(tx1, tx2), max(ty1, ty2))
            a = max(t_in, near)
            t_far = max(t_out, a)
            k_lo = min(zb / a, zb / t_far)
            k_hi = max(zt / a, zt / t_far)
            r0 = min(max(np.ceil((k_top - k_hi) / dk - 0.5), 0.0), vh)
            r1 = min(max(np.floor((k_top - k_lo) / dk - 0.5), -1.0), vh - 1)
            ir0, ir1 = np.int64(r0), np.int64(r1)
            if not (t_in < t_out and t_out > near and ir1 >= ir0):
                continue
            out_box[m] = bi
            out_near[m] = a
            if txn >= tyn:
                out_side[m] = 1 if dx > 0 else 0
                out_s[m] = oy + t_in * dy + hw
                out_width[m] = 2 * hw
            else:
                out_side[m] = 3 if dy > 0 else 2
                out_s[m] = ox + t_in * dx + hl
                out_width[m] = 2 * hl
            key = (np.int64(a * depth_scale) << 32) | m
            i = ir0 * vw + col
            for _ in range(ir1 - ir0 + 1):
                if key < vbuf[i]:
                    vbuf[i] = key
                i += vw
            m += 1
    return m


def _pair_geometry(box, side, s, width, near, bcat, bkind, byaw, bzb, bzt, cz, side_normal, sun_off, k_lo, k_hi,
                   inv_visibility, strip_ids, levels, metric, lamp_half,
                   out_strip, out_a, out_c0, out_zb, out_zt, out_scale, out_low, out_facing, out_haze_arg):
    """surfaces.pair_strips and the arithmetic of surfaces.pair_look before its cos and exp.

    ``strip_ids``: STRIP's windows, wall, van, car, pillar, van_head, car_head, van_tail,
    car_tail, two_wheeler, pedestrian, lamps; ``out_strip`` is the strip's offset."""
    (windows, wall, van_s, car_s, pillar, van_head, car_head, van_tail, car_tail, two_wheeler, pedestrian,
     lamps) = (strip_ids[0], strip_ids[1], strip_ids[2], strip_ids[3], strip_ids[4], strip_ids[5],
               strip_ids[6], strip_ids[7], strip_ids[8], strip_ids[9], strip_ids[10], strip_ids[11])
    for p in range(box.size):
        bi = box[p]
        cat, kind, sd, si, wi = bcat[bi], bkind[bi], side[p], s[p], width[p]
        strip = 0
        scale = metric
        if cat == 0:  # BUILDING
            sm = si - np.floor(si * (1 / 2.6)) * 2.6
            strip = windows if (sm > 0.7) and (sm < 1.9) else wall
        elif cat == 1:  # VEHICLE
            van = kind == 1
            lamp = (sd < 2) and ((si < 0.38) or (si > wi - 0.38))
            glass = (si > 0.12) and (si < wi - 0.12) and ((not van) or (sd < 2) or (si > wi - 1.4))
            body = van_s if van else car_s
            plain = body if glass else pillar
            g = 1 if glass else 0
            head = (van_head if van else car_head) + g
            tail = (van_tail if van else car_tail) + g
            st = (head if sd == 0 else tail) if lamp else plain
            two = (kind == 2) or (kind == 3)  # MOTORBIKE, BICYCLE
            strip = two_wheeler if two else st
            scale = (levels - 1) / (bzt[bi] - bzb[bi])
        elif cat == 2:  # PEDESTRIAN
            strip = pedestrian
        if cat == 4 and sd == 0 and abs(si - wi / 2) < lamp_half:  # HEAD
            strip = lamps
            scale = (levels - 1) / (bzt[bi] - bzb[bi])
        zb, zt, rl = bzb[bi] - cz, bzt[bi] - cz, near[p]
        out_strip[p] = strip * levels
        out_scale[p] = scale
        out_a[p] = rl * scale
        out_c0[p] = zb * scale
        out_zb[p], out_zt[p] = zb, zt
        out_low[p] = (zt < 0) or (zb > 0)
        out_facing[p] = byaw[bi] + side_normal[sd] - sun_off
        km = min(max((zb + zt) / (2 * rl), k_lo), k_hi)
        out_haze_arg[p] = rl * np.sqrt(1 + km * km) * inv_visibility


def _pair_colours(box, cos_facing, f, slots, emissive, sun_direct, ambient, light, haze, out):
    """The lit, hazed, packed slot colours of surfaces.pair_look: out[slot * n + pair]."""
    n = box.size
    one = np.float32(1)
    for p in range(n):
        bi = box[p]
        ff = f[p]
        sun = sun_direct * max(cos_facing[p], 0.0) + ambient
        lit = np.float32(sun * ff)
        om = one - ff
        for slot in range(slots.shape[0]):
            v = np.uint32(0)
            for ch in range(3):
                c = slots[slot, ch, bi]
                if emissive[slot, bi]:
                    x = c * ff
                else:
                    x = c * (light[ch] * lit)
                x = x + haze[ch] * om
                x = min(max(x, np.float32(0)), np.float32(255))
                v |= np.uint32(x) << np.uint32(8 * ch)
            out[slot * n + p] = v


def _box_slots(cat, kind, color, consts, lamp_slot, slots, emissive):
    """surfaces.box_slots: ``consts`` rows window, glass, dark, headlight, tail, skin, hair,
    then lit and unlit per light state; ``lamp_slot[state]``: its slot on a head."""
    f72, f35, f22 = np.float32(0.72), np.float32(0.35), np.float32(22)
    for i in range(cat.size):
        for slot in range(slots.shape[0]):
            for ch in range(3):
                slots[slot, ch, i] = np.float32(color[i, ch])
            emissive[slot, i] = False
        c, k = cat[i], kind[i]
        for ch in range(3):
            base = slots[0, ch, i]
            if c == 0:  # BUILDING
                slots[1, ch, i] = consts[0, ch]
                slots[2, ch, i] = base * f72
            elif c == 1:  # VEHICLE
                slots[1, ch, i] = consts[1, ch]
                slots[2, ch, i] = consts[2, ch]
                slots[4, ch, i] = consts[4, ch]
                if k == 3:  # BICYCLE
                    slots[3, ch, i] = consts[5, ch]
                elif k == 2:  # MOTORBIKE
                    slots[3, ch, i] = consts[2, ch]
                else:
                    slots[3, ch, i] = consts[3, ch]
                    emissive[3, i] = True
            elif c == 2:  # PEDESTRIAN
                slots[1, ch, i] = base * f35 + f22
                slots[2, ch, i] = consts[5, ch]
                slots[3, ch, i] = consts[6, ch]
            elif c == 4:  # HEAD
                n_states = lamp_slot.size
                for state in range(n_states):
                    on = k == state
                    slots[lamp_slot[state], ch, i] = consts[7 + state if on else 7 + n_states + state, ch]
                    if on:
                        emissive[lamp_slot[state], i] = True


def _to_ego(m, ex, ey, eyaw, c, s, max_range, out, start):
    """boxes.to_ego of the rows of ``m`` into ``out[start:]``; the rows written."""
    k = start
    for i in range(m.shape[0]):
        dx, dy = m[i, 0] - ex, m[i, 1] - ey
        reach = max_range + m[i, 3] + m[i, 4]
        if dx * dx + dy * dy < reach * reach:
            for j in range(m.shape[1]):
                out[k, j] = m[i, j]
            out[k, 0] = c * dx + s * dy
            out[k, 1] = c * dy - s * dx
            out[k, 2] = m[i, 2] - eyaw
            k += 1
    return k - start


def _compose(out, vbuf, warp, empty, low_mask,
             ground_start, gx, gy, gc, gs, gcol0, grow0, cols_max, rows_max, ncols, codes, ground_base,
             sky_idx, table,
             slope, pa, pc0, pzb, pzt, pnear, pscale, plow, pstrip, strips, levels, packed, npairs):
    """RGB bytes of every pixel: the winning pair's strip colour, else ground or sky."""
    n = warp.size
    n_sky = ground_start
    for i in range(n):
        key = vbuf[warp[i]]
        if key != empty:
            p = key & low_mask
            k = slope[i]
            if plow[p]:
                rl, zt, zb = pnear[p], pzt[p], pzb[p]
                kr = k * rl
                if kr > zt:
                    rho = zt / k
                elif kr < zb:
                    rho = zb / k
                else:
                    rho = rl
                lv = (k * rho - zb) * pscale[p]
            else:
                lv = k * pa[p] - pc0[p]
            if lv > -_LIMIT and lv < _LIMIT:
                li = np.int64(lv)
            else:
                li = _I64_MIN
            if li < 0:
                li = 0
            elif li > levels - 1:
                li = levels - 1
            slot = np.int64(strips[pstrip[p] + li])
            v = packed[slot * npairs + p]
        elif i < n_sky:
            v = table[sky_idx[i]]
        else:
            g = i - ground_start
            col = gc * gx[g] - gs * gy[g]
            col += gcol0
            row = gs * gx[g] + gc * gy[g]
            row += grow0
            if col < 0:
                col = np.float32(0)
            if col > cols_max:
                col = cols_max
            if row < 0:
                row = np.float32(0)
            if row > rows_max:
                row = rows_max
            flat = np.int32(row) * ncols + np.int32(col)
            v = table[ground_base[g] + codes[flat]]
        out[3 * i] = v & 0xFF
        out[3 * i + 1] = (v >> 8) & 0xFF
        out[3 * i + 2] = (v >> 16) & 0xFF


cast = compiled(_cast)
pair_geometry = compiled(_pair_geometry)
pair_colours = compiled(_pair_colours)
box_slots = compiled(_box_slots)
compose = compiled(_compose)
to_ego = compiled(_to_ego)
