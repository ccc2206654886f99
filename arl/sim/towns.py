"""Town content on top of the road geometry: generator, buildings, ground raster.

Traffic counts. NoCrash gives counts for CARLA's Town01 (20/125 regular, 100/400
dense) and Town02 (15/100, 70/300). We take CARLA Town01 as about 2.9 km of two-way
road and Town02 as about 1.5 km (our reading of the maps, not a published figure).
``town01`` (2.9 km) and ``town02`` (1.5 km) are laid out to within 5 % of those, so
they use the NoCrash counts as they are. A generated town scales Town01's counts by its
own road length: ``round(count * length_m / 2900)``, so it has Town01's density.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from arl.sim import road as R
from arl.sim.scene import (CROSSWALK, GRASS, KERB, LANE_MARKING, ROAD, SIDEWALK,
                           STOP_LINE, StaticScene)

CARLA_TOWN01_ROAD_M = 2900.0
NOCRASH_TOWN01 = {"empty": (0, 0), "regular": (20, 125), "dense": (100, 400)}


def scaled_traffic(length_m: float) -> tuple:
    k = length_m / CARLA_TOWN01_ROAD_M
    return tuple((name, (round(v * k), round(w * k))) for name, (v, w) in NOCRASH_TOWN01.items())


@lru_cache(maxsize=16)
def roadmap(spec: R.TownSpec) -> R.RoadMap:
    """Built once per process and town: the map is never mutated by a world."""
    return R.build(spec)


def generate(seed: int, name: str | None = None) -> R.TownSpec:
    """A random grid town: 3-5 columns/rows, jittered spacing, some edges dropped.

    Edges are dropped only where no node falls below degree 2 and the network stays
    connected, so every route has a way back.
    """
    rng = np.random.default_rng(seed)
    nx_, ny_ = int(rng.integers(3, 6)), int(rng.integers(3, 6))
    xs = np.concatenate([[0.0], np.cumsum(rng.uniform(75, 110, nx_ - 1))]).round(1)
    ys = np.concatenate([[0.0], np.cumsum(rng.uniform(70, 105, ny_ - 1))]).round(1)
    edges = [((i, j), (i + di, j + dj)) for i in range(nx_) for j in range(ny_)
             for di, dj in ((1, 0), (0, 1)) if i + di < nx_ and j + dj < ny_]
    removed: set = set()
    for k in rng.permutation(len(edges))[: len(edges) // 6]:
        trial = removed | {edges[k]}
        if _valid(edges, trial):
            removed = trial
    spec = R.TownSpec(name or f"gen{seed}", tuple(xs), tuple(ys), frozenset(removed),
                      style="town01" if seed % 2 == 0 else "town02", seed=seed)
    length = R.build(spec).road_length_m
    return R.TownSpec(spec.name, spec.xs, spec.ys, spec.removed, spec.style, seed,
                      scaled_traffic(length))


def _valid(edges, removed) -> bool:
    keep = [e for e in edges if e not in removed]
    deg: dict = {}
    for a, b in keep:
        deg[a] = deg.get(a, 0) + 1
        deg[b] = deg.get(b, 0) + 1
    if min(deg.values()) < 2:
        return False
    adj: dict = {}
    for a, b in keep:
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    start = next(iter(adj))
    seen, todo = {start}, [start]
    while todo:
        for m in adj[todo.pop()]:
            if m not in seen:
                seen.add(m)
                todo.append(m)
    return len(seen) == len(adj)


def _cells(x0, y0, res, shape, bbox):
    """Row/col slices and cell-centre coordinates of the raster window over ``bbox``."""
    c0 = max(0, int((bbox[0] - x0) / res))
    r0 = max(0, int((bbox[1] - y0) / res))
    c1 = min(shape[1], int((bbox[2] - x0) / res) + 1)
    r1 = min(shape[0], int((bbox[3] - y0) / res) + 1)
    xs = x0 + (np.arange(c0, c1) + 0.5) * res
    ys = y0 + (np.arange(r0, r1) + 0.5) * res
    return slice(r0, r1), slice(c0, c1), xs[None, :], ys[:, None]


def _paint(grid, x0, y0, res, paths: R.PathSet, lat_lo, lat_hi, value, s_pad=0.0):
    """Set ``value`` where a cell lies in a path's band ``lat_lo <= lat <= lat_hi``."""
    for i in range(len(paths)):
        s = np.linspace(0, paths.length[i], 9)
        x, y, _ = paths.pose(np.full(9, i), s)
        m = max(abs(lat_lo), abs(lat_hi)) + 1.0
        rs, cs, gx, gy = _cells(x0, y0, res, grid.shape,
                                (x.min() - m, y.min() - m, x.max() + m, y.max() + m))
        if gx.size == 0 or gy.size == 0:
            continue
        ss, lat = paths.local(i, gx, gy)
        inside = (ss >= -s_pad) & (ss <= paths.length[i] + s_pad) & (lat >= lat_lo) & (lat <= lat_hi)
        grid[rs, cs][inside] = value


def _edge_local(rm: R.RoadMap, e: int, gx, gy):
    d = rm.edge_dir[e]
    dx, dy = gx - rm.edge_start[e, 0], gy - rm.edge_start[e, 1]
    return dx * d[0] + dy * d[1], -dx * d[1] + dy * d[0]


def _ground(rm: R.RoadMap, res: float):
    x0, y0, x1, y1 = rm.extent
    shape = (int(math.ceil((y1 - y0) / res)), int(math.ceil((x1 - x0) / res)))
    g = np.full(shape, GRASS, np.uint8)
    sw = R.SIDEWALK_HALF
    _paint(g, x0, y0, res, rm.sidewalks.paths, -sw, sw, SIDEWALK)
    road = np.zeros(shape, bool)
    _paint(road, x0, y0, res, rm.paths, -R.LANE_WIDTH / 2 - 0.02, R.LANE_WIDTH / 2 + 0.02, True)
    g[road] = ROAD
    near = road.copy()
    for _ in range(max(1, int(round(0.3 / res)))):
        near[1:] |= near[:-1].copy()
        near[:-1] |= near[1:].copy()
        near[:, 1:] |= near[:, :-1].copy()
        near[:, :-1] |= near[:, 1:].copy()
    g[near & (g == SIDEWALK)] = KERB
    hw = R.LANE_WIDTH
    for e in range(len(rm.edge_len)):
        a, b = rm.edge_nodes[e]
        L = rm.edge_len[e]
        s0 = rm.edge_start[e]
        s1 = s0 + rm.edge_dir[e] * L
        bb = (min(s0[0], s1[0]) - hw, min(s0[1], s1[1]) - hw, max(s0[0], s1[0]) + hw, max(s0[1], s1[1]) + hw)
        rs, cs, gx, gy = _cells(x0, y0, res, shape, bb)
        t, q = _edge_local(rm, e, gx, gy)
        win = g[rs, cs]
        on = (t >= 0) & (t <= L) & (np.abs(q) <= hw)
        lo = 5.0 if rm.node_signalised[a] else 0.0
        hi = L - 5.0 if rm.node_signalised[b] else L
        dash = on & (np.abs(q) <= max(0.08, res / 2)) & ((t % 6.0) < 3.0) & (t > lo) & (t < hi)
        win[dash] = LANE_MARKING
        zebra = (np.floor((q + hw) / 0.6) % 2 == 0)
        stop_w = 0.25
        for end, sig in ((0.0, rm.node_signalised[a]), (L, rm.node_signalised[b])):
            if not sig:
                continue
            dist = np.abs(t - end)
            win[on & (dist >= 0.5) & (dist <= 3.5) & zebra] = CROSSWALK
            incoming = (q >= 0) if end == 0.0 else (q <= 0)
            win[on & incoming & (np.abs(dist - R.STOP_BACK) <= stop_w)] = STOP_LINE
        g[rs, cs] = win
    return g


def buildings(rm: R.RoadMap):
    """The town's buildings, placed once per process and town (see :func:`place_buildings`)."""
    return _buildings(rm.spec)


@lru_cache(maxsize=16)
def _buildings(spec: R.TownSpec):
    return place_buildings(roadmap(spec))


def place_buildings(rm: R.RoadMap):
    """Boxes along the edges of every block and around the town, on grass only.

    Lots are proposed along each side of each grid cell (and of a ring of cells
    outside the town), then kept only where their footprint, padded by a metre,
    touches neither road nor sidewalk nor an earlier building: so curves, T-junctions
    and merged blocks need no special cases.
    """
    rng = np.random.default_rng(rm.spec.seed + 1000)
    res = 0.5
    x0, y0, x1, y1 = rm.extent
    shape = (int(math.ceil((y1 - y0) / res)), int(math.ceil((x1 - x0) / res)))
    busy = np.zeros(shape, bool)
    _paint(busy, x0, y0, res, rm.sidewalks.paths, -R.SIDEWALK_HALF - 0.5, R.SIDEWALK_HALF + 0.5, True)
    _paint(busy, x0, y0, res, rm.paths, -R.LANE_WIDTH, R.LANE_WIDTH, True)
    xs = [x0 + 10] + list(rm.spec.xs) + [x1 - 10]
    ys = [y0 + 10] + list(rm.spec.ys) + [y1 - 10]
    inset = R.SIDEWALK_OFFSET + R.SIDEWALK_HALF + 2.0
    boxes = []
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            bx0, bx1 = xs[i] + inset, xs[i + 1] - inset
            by0, by1 = ys[j] + inset, ys[j + 1] - inset
            if bx1 - bx0 < 8 or by1 - by0 < 8:
                continue
            for side in range(4):
                horiz = side in (0, 2)
                a0, a1 = (bx0, bx1) if horiz else (by0, by1)
                u = a0
                while u < a1 - 6:
                    w = float(rng.uniform(8, 22))
                    depth = float(rng.uniform(8, 16))
                    w = min(w, a1 - u)
                    if horiz:
                        cy = by0 + depth / 2 if side == 0 else by1 - depth / 2
                        box = (u + w / 2, cy, w / 2, depth / 2)
                    else:
                        cx = bx0 + depth / 2 if side == 3 else bx1 - depth / 2
                        box = (cx, u + w / 2, depth / 2, w / 2)
                    u += w + float(rng.uniform(1, 6))
                    cx, cy, hx, hy = box
                    c0, c1 = int((cx - hx - 1 - x0) / res), int((cx + hx + 1 - x0) / res) + 1
                    r0, r1 = int((cy - hy - 1 - y0) / res), int((cy + hy + 1 - y0) / res) + 1
                    if c0 < 0 or r0 < 0 or c1 > shape[1] or r1 > shape[0] or busy[r0:r1, c0:c1].any():
                        continue
                    busy[r0:r1, c0:c1] = True
                    boxes.append((cx, cy, hx, hy, 0.0, float(rng.uniform(6, 24))))
    arr = np.array(boxes, np.float32).reshape(-1, 6)
    return arr, rng.integers(0, 6, len(arr)).astype(np.int32)


def solid_raster(rm: R.RoadMap, res: float = 0.25):
    """Boolean raster of building footprints, for O(1) static-collision lookups."""
    x0, y0, x1, y1 = rm.extent
    shape = (int(math.ceil((y1 - y0) / res)), int(math.ceil((x1 - x0) / res)))
    solid = np.zeros(shape, bool)
    for cx, cy, hx, hy, _, _ in buildings(rm)[0]:
        c0, c1 = int((cx - hx - x0) / res), int((cx + hx - x0) / res)
        r0, r1 = int((cy - hy - y0) / res), int((cy + hy - y0) / res)
        solid[r0:r1, c0:c1] = True
    return solid


@lru_cache(maxsize=8)
def _static(spec: R.TownSpec, res: float) -> StaticScene:
    rm = roadmap(spec)
    b, style = buildings(rm)
    x0, y0, _, _ = rm.extent
    return StaticScene(name=spec.name, ground=_ground(rm, res), x0=x0, y0=y0, res=res,
                       buildings=b, building_style=style, light_poles=rm.light_poles,
                       style=spec.style)


def static_scene(rm: R.RoadMap, res: float = 0.15) -> StaticScene:
    return _static(rm.spec, float(res))
