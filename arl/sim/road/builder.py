"""Town geometry: lanes, junctions and sidewalks of an axis-aligned grid town.

Lanes are built as highway-env ``StraightLane`` / ``CircularLane`` objects in a
``RoadNetwork`` (so that anyone can query them with the familiar API), and the same
geometry is mirrored into a :class:`PathSet`: flat numpy arrays that evaluate positions
and headings of many agents in one call. Stepping hundreds of agents through
highway-env's per-object methods would cost a Python call per agent and frame; the
mirror is checked against the lane objects in the tests.

Layout rules (right-hand traffic, one 3.5 m lane each way):
- a node of degree >= 3 is a signalised junction of half-size ``JUNCTION_HALF``; its
  connectors are straight lanes and quarter circles;
- a node of degree 2 with perpendicular arms is a curve of radius ``CURVE_RADIUS``;
- a node of degree 2 with collinear arms is a plain continuation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

LANE_WIDTH = 3.5
JUNCTION_HALF = 10.0
CURVE_RADIUS = 16.0
PASS_HALF = 2.0
SIDEWALK_OFFSET = 5.0  # pedestrians' path, from the road centreline
SIDEWALK_HALF = 1.5  # sidewalk from 3.5 m to 6.5 m off the centreline
STOP_BACK = 4.5  # stop line, metres before the end of an approach lane
# Signal heads stand at the near-right corner of the junction, LIGHT_AHEAD_M past the
# stop line and LIGHT_HEAD_M high: a car waiting at the line still has the head ~22 deg
# off its axis and inside the camera's view, so the red-light label (10 m, 50 deg ahead)
# is never set on frames where the light cannot be seen.
LIGHT_HEAD_M = 3.0
LIGHT_AHEAD_M = 5.0
CROSSWALK_SIGMA = 2.0  # crosswalk centre, metres from the junction box edge

DIRS = np.array([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)])  # E N W S
STRAIGHT, LEFT, RIGHT = 0, 1, 2  # connector turn kinds


def _left(v: np.ndarray) -> np.ndarray:
    return np.array([-v[1], v[0]])


def _right(v: np.ndarray) -> np.ndarray:
    return np.array([v[1], -v[0]])


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


class PathSet:
    """Straight segments and circular arcs as arrays, evaluated many at a time.

    Arc convention is highway-env's ``CircularLane``: ``phi = phase0 + sign * s / r``
    and ``pos = centre + (r - lat * sign) * (cos phi, sin phi)``; ``sign = +1`` runs
    counter-clockwise. ``lat > 0`` is to the left of the direction of travel.
    """

    def __init__(self, items: list[tuple]):
        n = len(items)
        self.is_arc = np.zeros(n, bool)
        self.start = np.zeros((n, 2))
        self.dir = np.zeros((n, 2))
        self.length = np.zeros(n)
        self.center = np.zeros((n, 2))
        self.radius = np.ones(n)
        self.phase0 = np.zeros(n)
        self.sign = np.ones(n)
        for i, it in enumerate(items):
            if it[0] == "line":
                _, a, b = it
                d = np.asarray(b, float) - np.asarray(a, float)
                self.start[i] = a
                self.length[i] = np.hypot(*d)
                self.dir[i] = d / self.length[i]
            else:
                _, c, r, ph, sg = it
                self.is_arc[i] = True
                self.center[i], self.radius[i], self.phase0[i], self.sign[i] = c, r, ph, sg
                self.length[i] = r * np.pi / 2
                self.start[i] = np.asarray(c) + r * np.array([math.cos(ph), math.sin(ph)])
        self.yaw0 = np.arctan2(self.dir[:, 1], self.dir[:, 0])
        # plain-float copies: one scalar query in pure Python is ~10x faster than numpy
        self.table = np.column_stack([self.is_arc, self.start, self.dir, self.center, self.radius,
                                      self.phase0, self.sign, self.yaw0])
        self._rows = [tuple(map(float, r)) for r in self.table]

    def pose1(self, i: int, s: float, lat: float = 0.0) -> tuple[float, float, float]:
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, yaw0 = self._rows[i]
        if arc:
            phi = ph + sg * s / r
            rr = r - lat * sg
            return cx + rr * math.cos(phi), cy + rr * math.sin(phi), phi + sg * math.pi / 2
        return sx + s * dx - lat * dy, sy + s * dy + lat * dx, yaw0

    def local_one(self, i: int, x: np.ndarray, y: np.ndarray):
        """(s, lat) of many points in one path: the cheap case of :meth:`local`."""
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, _ = self._rows[i]
        if arc:
            ux, uy = x - cx, y - cy
            dphi = (np.arctan2(uy, ux) - ph + np.pi) % (2 * np.pi) - np.pi
            return sg * r * dphi, sg * (r - np.hypot(ux, uy))
        ux, uy = x - sx, y - sy
        return ux * dx + uy * dy, uy * dx - ux * dy

    def local1(self, i: int, x: float, y: float) -> tuple[float, float]:
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, _ = self._rows[i]
        if arc:
            phi = math.atan2(y - cy, x - cx)
            dphi = (phi - ph + math.pi) % (2 * math.pi) - math.pi
            return sg * dphi * r, sg * (r - math.hypot(x - cx, y - cy))
        return (x - sx) * dx + (y - sy) * dy, -(x - sx) * dy + (y - sy) * dx

    def __len__(self) -> int:
        return len(self.length)

    def pose(self, idx, s, lat=0.0):
        """World (x, y, yaw) of points at arc length ``s`` and offset ``lat``."""
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, yaw0 = self.table[idx].T
        phi = ph + sg * s / r
        rr = r - lat * sg
        arc = arc > 0.5
        x = np.where(arc, cx + rr * np.cos(phi), sx + s * dx - lat * dy)
        y = np.where(arc, cy + rr * np.sin(phi), sy + s * dy + lat * dx)
        yaw = np.where(arc, phi + sg * (np.pi / 2), yaw0)
        return x, y, yaw

    def xy(self, idx, s, lat=0.0):
        """:meth:`pose` without the heading, for callers that only need positions."""
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, _ = self.table[idx].T
        phi = ph + sg * s / r
        rr = r - lat * sg
        arc = arc > 0.5
        return (np.where(arc, cx + rr * np.cos(phi), sx + s * dx - lat * dy),
                np.where(arc, cy + rr * np.sin(phi), sy + s * dy + lat * dx))

    def local(self, idx, x, y):
        """(s, lat) of world points in paths ``idx`` (both broadcast)."""
        arc = self.is_arc[idx]
        dx = x - self.start[idx, 0]
        dy = y - self.start[idx, 1]
        d = self.dir[idx]
        cx = x - self.center[idx, 0]
        cy = y - self.center[idx, 1]
        sg = self.sign[idx]
        r = self.radius[idx]
        phi = np.arctan2(cy, cx)
        s_arc = sg * wrap(phi - self.phase0[idx]) * r
        lat_arc = sg * (r - np.hypot(cx, cy))
        s = np.where(arc, s_arc, dx * d[..., 0] + dy * d[..., 1])
        lat = np.where(arc, lat_arc, -dx * d[..., 1] + dy * d[..., 0])
        return s, lat


@dataclass(frozen=True)
class TownSpec:
    """A grid town: column x's, row y's, and the grid edges left out.

    ``removed`` holds edges as ``((i, j), (i2, j2))`` grid-index pairs. ``traffic``
    maps a preset name to (vehicles, walkers).
    """

    name: str
    xs: tuple[float, ...]
    ys: tuple[float, ...]
    removed: frozenset = frozenset()
    style: str = "town01"
    seed: int = 0
    traffic: tuple = (("empty", (0, 0)), ("regular", (20, 125)), ("dense", (100, 400)))

    def presets(self) -> dict[str, tuple[int, int]]:
        return dict(self.traffic)


@dataclass
class Sidewalks:
    """Closed sidewalk loops (one around each block and one around the town).

    Pieces are paths in ``paths``; ``piece_loop``/``piece_off`` place each piece in its
    loop, and ``gstart`` is each piece's start in one global coordinate (loops laid end
    to end) so that a position is one float and crossing points are a sorted array.
    ``side_edge[p]`` / ``side_sigma_sign[p]`` tell which road edge a side piece runs
    along (-1 for corner pieces) and ``side_twin[p]`` the piece across the road.
    """

    paths: PathSet
    piece_loop: np.ndarray
    gstart: np.ndarray
    loop_start: np.ndarray
    loop_len: np.ndarray
    side_edge: np.ndarray
    side_forward: np.ndarray
    side_twin: np.ndarray
    crosswalks: np.ndarray  # [C, 2] (edge, sigma)


@dataclass
class RoadMap:
    """All the geometry the world needs, built once per town (see :func:`build`)."""

    spec: TownSpec
    network: object
    lanes: list
    paths: PathSet
    is_connector: np.ndarray
    lane_turn: np.ndarray
    lane_node: np.ndarray
    lane_approach: np.ndarray
    succ: np.ndarray  # [n_lanes, 3], -1 padded
    n_succ: np.ndarray
    node_pos: np.ndarray
    node_half: np.ndarray
    node_signalised: np.ndarray
    edge_nodes: np.ndarray  # [E, 2]
    edge_start: np.ndarray  # centreline point at node a's box edge
    edge_dir: np.ndarray
    edge_len: np.ndarray  # between box edges = lane length
    edge_lanes: np.ndarray  # [E, 2] (a->b lane, b->a lane)
    approach_lane: np.ndarray
    approach_junction: np.ndarray
    approach_order: np.ndarray  # index of the approach within its junction's cycle
    junction_size: np.ndarray  # approaches per signalised node (0 elsewhere)
    light_poles: np.ndarray
    sidewalks: Sidewalks
    extent: tuple[float, float, float, float]
    lane_grid: dict = field(repr=False, default_factory=dict)
    grid_cell: float = 10.0

    @property
    def n_lanes(self) -> int:
        return len(self.paths)

    @property
    def road_length_m(self) -> float:
        """Centreline length of the road network, junction boxes included."""
        e = float(self.edge_len.sum())
        conn = self.paths.length[self.is_connector & (self.lane_turn == STRAIGHT)].sum()
        curves = self.paths.length[self.is_connector & ~self.node_signalised[self.lane_node]]
        return e + float(conn) / 2 + float(curves.sum()) / 2

    def stop_s(self, lane):
        return self.paths.length[lane] - STOP_BACK

    def lanes_near(self, x: float, y: float) -> np.ndarray:
        key = (int(math.floor(x / self.grid_cell)), int(math.floor(y / self.grid_cell)))
        return self.lane_grid.get(key, _EMPTY)

    @cached_property
    def buildings(self):
        from arl.sim.towns import place_buildings

        return place_buildings(self)

    def static_scene(self, res: float = 0.15):
        from arl.sim.towns import static_scene

        return static_scene(self, res)


_EMPTY = np.zeros(0, np.int64)


def _node_half(arms: list[int]) -> float:
    if len(arms) >= 3:
        return JUNCTION_HALF
    if (arms[1] - arms[0]) % 2 == 1:
        return CURVE_RADIUS
    return PASS_HALF


def build(spec: TownSpec) -> RoadMap:
    """Lay out lanes, junctions, lights and sidewalks of ``spec``."""
    from highway_env.road.lane import CircularLane, LineType, StraightLane
    from highway_env.road.road import RoadNetwork

    nx_, ny_ = len(spec.xs), len(spec.ys)
    removed = {frozenset(e) for e in spec.removed}
    grid_edges = []
    for i in range(nx_):
        for j in range(ny_):
            for di, dj in ((1, 0), (0, 1)):
                a, b = (i, j), (i + di, j + dj)
                if b[0] < nx_ and b[1] < ny_ and frozenset((a, b)) not in removed:
                    grid_edges.append((a, b))
    used = sorted({n for e in grid_edges for n in e})
    nid = {n: k for k, n in enumerate(used)}
    node_pos = np.array([(spec.xs[i], spec.ys[j]) for i, j in used], float)
    arms: list[dict[int, int]] = [dict() for _ in used]  # direction -> edge id
    edge_nodes = []
    for e, (a, b) in enumerate(grid_edges):
        d = 0 if b[0] > a[0] else 1
        arms[nid[a]][d] = e
        arms[nid[b]][d + 2] = e
        edge_nodes.append((nid[a], nid[b]))
    edge_nodes = np.array(edge_nodes)
    for n, ar in enumerate(arms):
        if len(ar) < 2:
            raise ValueError(f"town {spec.name}: node {used[n]} is a dead end")
    half = np.array([_node_half(sorted(ar)) for ar in arms])
    signalised = np.array([len(ar) >= 3 for ar in arms])

    net = RoadNetwork()
    items, lanes, meta = [], [], []  # meta: (is connector, turn, node it ends at / crosses)
    lt = (LineType.NONE, LineType.NONE)

    def add(frm, to, item, hw_lane, m):
        net.add_lane(frm, to, hw_lane)
        items.append(item)
        lanes.append(hw_lane)
        meta.append(m)
        return len(items) - 1

    E = len(edge_nodes)
    edge_start = np.zeros((E, 2))
    edge_dir = np.zeros((E, 2))
    edge_len = np.zeros(E)
    edge_lanes = np.zeros((E, 2), int)
    lane_out: dict[tuple[int, int], int] = {}  # (node, dir) -> lane leaving along dir
    lane_in: dict[tuple[int, int], int] = {}  # (node, arm) -> lane arriving from arm
    for e, (a, b) in enumerate(edge_nodes):
        pa, pb = node_pos[a], node_pos[b]
        d = (pb - pa) / np.linalg.norm(pb - pa)
        dd = int(np.argmax(DIRS @ d))
        edge_dir[e] = d
        edge_start[e] = pa + d * half[a]
        edge_len[e] = np.linalg.norm(pb - pa) - half[a] - half[b]
        if edge_len[e] < 20:
            raise ValueError(f"town {spec.name}: edge {e} too short")
        for k, (u, v, du) in enumerate(((a, b, dd), (b, a, (dd + 2) % 4))):
            vec = DIRS[du]
            s0 = node_pos[u] + vec * half[u] + _right(vec) * LANE_WIDTH / 2
            s1 = node_pos[v] - vec * half[v] + _right(vec) * LANE_WIDTH / 2
            li = add(f"{u}:out{du}", f"{v}:in{(du + 2) % 4}", ("line", s0, s1),
                     StraightLane(s0, s1, LANE_WIDTH, lt), (False, -1, v))
            edge_lanes[e, k] = li
            lane_out[(u, du)] = li
            lane_in[(v, (du + 2) % 4)] = li

    for n, ar in enumerate(arms):
        p, h = node_pos[n], half[n]
        for k in ar:
            dh = (k + 2) % 4
            hv = DIRS[dh]
            e0 = p - hv * h + _right(hv) * LANE_WIDTH / 2
            for m in ar:
                if m == k:
                    continue
                mv = DIRS[m]
                x1 = p + mv * h + _right(mv) * LANE_WIDTH / 2
                frm, to = f"{n}:in{k}", f"{n}:out{m}"
                if m == dh:
                    add(frm, to, ("line", e0, x1), StraightLane(e0, x1, LANE_WIDTH, lt),
                        (True, STRAIGHT, n))
                    continue
                turn = LEFT if m == (dh + 1) % 4 else RIGHT
                side = -_right(hv) if turn == LEFT else _right(hv)
                c = p + (side - hv) * h
                r = h + LANE_WIDTH / 2 if turn == LEFT else h - LANE_WIDTH / 2
                sg = 1.0 if turn == LEFT else -1.0
                ph = math.atan2(e0[1] - c[1], e0[0] - c[0])
                hw = CircularLane(c, r, ph, ph + sg * np.pi / 2, sg > 0, LANE_WIDTH, lt)
                add(frm, to, ("arc", c, r, ph, sg), hw, (True, turn, n))

    paths = PathSet(items)
    meta_a = np.array(meta, dtype=object)
    is_conn = meta_a[:, 0].astype(bool)
    lane_turn = meta_a[:, 1].astype(int)
    lane_node = meta_a[:, 2].astype(int)

    # successors through the network's node names
    n_l = len(items)
    succ = -np.ones((n_l, 3), int)
    index = {id(l): i for i, l in enumerate(lanes)}
    keys = [None] * n_l
    for frm, tos in net.graph.items():
        for to, ls in tos.items():
            for lane in ls:
                keys[index[id(lane)]] = (frm, to)
    by_from: dict[str, list[int]] = {}
    for i, (frm, _) in enumerate(keys):
        by_from.setdefault(frm, []).append(i)
    for i, (_, to) in enumerate(keys):
        nxt = by_from.get(to, [])  # road lane -> its connectors -> the next road lane
        succ[i, : len(nxt)] = nxt
    n_succ = (succ >= 0).sum(1)

    # traffic-light approaches: the road lanes entering a signalised junction
    appr_lane, appr_junc, appr_order, poles = [], [], [], []
    junction_size = np.zeros(len(arms), int)
    lane_approach = -np.ones(n_l, int)
    for n, ar in enumerate(arms):
        if not signalised[n]:
            continue
        for order, k in enumerate(sorted(ar)):
            li = lane_in[(n, k)]
            a_id = len(appr_lane)
            appr_lane.append(li)
            appr_junc.append(n)
            appr_order.append(order)
            lane_approach[li] = a_id
            kv = DIRS[k]
            pos = node_pos[n] + kv * (half[n] + STOP_BACK - LIGHT_AHEAD_M) + _left(kv) * 4.7
            poles.append((pos[0], pos[1], math.atan2(kv[1], kv[0]), LIGHT_HEAD_M))
        junction_size[n] = len(ar)
    for i in np.nonzero(is_conn)[0]:
        frm = keys[i][0]
        lane_approach[i] = lane_approach[lane_in[(lane_node[i], int(frm.split(":in")[1]))]]

    sidewalks = _sidewalks(node_pos, half, arms, edge_nodes, edge_len, signalised)
    margin = 40.0
    extent = (node_pos[:, 0].min() - margin, node_pos[:, 1].min() - margin,
              node_pos[:, 0].max() + margin, node_pos[:, 1].max() + margin)
    rm = RoadMap(
        spec=spec, network=net, lanes=lanes, paths=paths, is_connector=is_conn,
        lane_turn=lane_turn, lane_node=lane_node,
        lane_approach=lane_approach, succ=succ, n_succ=n_succ, node_pos=node_pos,
        node_half=half, node_signalised=signalised, edge_nodes=edge_nodes,
        edge_start=edge_start, edge_dir=edge_dir, edge_len=edge_len, edge_lanes=edge_lanes,
        approach_lane=np.array(appr_lane, int), approach_junction=np.array(appr_junc, int),
        approach_order=np.array(appr_order, int), junction_size=junction_size,
        light_poles=np.array(poles, np.float32).reshape(-1, 4), sidewalks=sidewalks,
        extent=extent,
    )
    rm.lane_grid = _lane_grid(paths, rm.grid_cell)
    return rm


def _lane_grid(paths: PathSet, cell: float) -> dict:
    """Grid cell -> lanes passing within a lane width of it, for O(1) localisation."""
    grid: dict[tuple[int, int], list[int]] = {}
    for i in range(len(paths)):
        s = np.linspace(0, paths.length[i], max(2, int(paths.length[i] / 1.0) + 1))
        x, y, _ = paths.pose(np.full(len(s), i), s)
        pad = LANE_WIDTH
        cells = set()
        for ox in (-pad, 0, pad):
            for oy in (-pad, 0, pad):
                cells.update(zip(np.floor((x + ox) / cell).astype(int), np.floor((y + oy) / cell).astype(int)))
        for c in cells:
            grid.setdefault(c, []).append(i)
    return {k: np.array(v, np.int64) for k, v in grid.items()}


def _sidewalks(node_pos, half, arms, edge_nodes, edge_len, signalised) -> Sidewalks:
    """Trace the sidewalk loops: corner pieces at nodes, side pieces along edges.

    Port ``('L', n, k)`` is the left side (looking out of node n along arm k) at the
    box edge and ``('R', n, k)`` the right side. Corner pieces go L(n, k1) -> R(n, k2)
    for consecutive arms counter-clockwise; side pieces go R(n, k) -> L(m, opposite).
    Every port has one piece in and one out, so the pieces form closed loops.
    """
    o = SIDEWALK_OFFSET
    pieces = {}  # start port -> (end port, item, edge, forward)
    for n, ar in enumerate(arms):
        p, h = node_pos[n], half[n]
        ks = sorted(ar)
        for idx, k1 in enumerate(ks):
            k2 = ks[(idx + 1) % len(ks)]
            g = (k2 - k1) % 4
            v1, v2 = DIRS[k1], DIRS[k2]
            a = p + v1 * h + _left(v1) * o
            b = p + v2 * h + _right(v2) * o
            if g == 2:
                item = ("line", a, b)
            else:
                c = p + (v1 + v2) * h
                r = h - o if g == 1 else h + o
                ph = math.atan2(a[1] - c[1], a[0] - c[0])
                item = ("arc", c, r, ph, -1.0 if g == 1 else 1.0)
            pieces[("L", n, k1)] = (("R", n, k2), item, -1, True)
    for e, (a, b) in enumerate(edge_nodes):
        d = DIRS[[k for k, ee in arms[a].items() if ee == e][0]]
        dd = int(np.argmax(DIRS @ d))
        for u, v, du, fwd in ((a, b, dd, True), (b, a, (dd + 2) % 4, False)):
            vec = DIRS[du]
            s0 = node_pos[u] + vec * half[u] + _right(vec) * o
            s1 = node_pos[v] - vec * half[v] + _right(vec) * o
            pieces[("R", u, du)] = (("L", v, (du + 2) % 4), ("line", s0, s1), e, fwd)
    order, loop_of, loops = [], [], []
    seen = set()
    for start in sorted(pieces, key=str):
        if start in seen:
            continue
        cur, lp = start, []
        while cur not in seen:
            seen.add(cur)
            lp.append(cur)
            cur = pieces[cur][0]
        loops.append(lp)
    for li, lp in enumerate(loops):
        order.extend(lp)
        loop_of.extend([li] * len(lp))
    paths = PathSet([pieces[k][1] for k in order])
    piece_loop = np.array(loop_of)
    gstart = np.concatenate([[0.0], np.cumsum(paths.length)[:-1]])
    loop_start = np.array([gstart[piece_loop == li][0] for li in range(len(loops))])
    loop_len = np.array([paths.length[piece_loop == li].sum() for li in range(len(loops))])
    side_edge = np.array([pieces[k][2] for k in order])
    side_forward = np.array([pieces[k][3] for k in order])
    twin = -np.ones(len(order), int)
    by_edge: dict[int, list[int]] = {}
    for i, e in enumerate(side_edge):
        if e >= 0:
            by_edge.setdefault(int(e), []).append(i)
    for i, j in by_edge.values():
        twin[i], twin[j] = j, i
    cw = []
    for e, (a, b) in enumerate(edge_nodes):
        if signalised[a]:
            cw.append((e, CROSSWALK_SIGMA))
        if signalised[b]:
            cw.append((e, edge_len[e] - CROSSWALK_SIGMA))
    return Sidewalks(paths, piece_loop, gstart, loop_start, loop_len, side_edge,
                     side_forward, twin, np.array(cw, float).reshape(-1, 2))
