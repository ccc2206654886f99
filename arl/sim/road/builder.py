"""Building a town's :class:`RoadMap` from its :class:`TownSpec`, step by step: the grid
graph, the road lanes along its edges, the connectors through its nodes, the lane graph,
the signal approaches, the sidewalks and a lookup grid of lanes."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from arl.sim.road.layout import (CURVE_RADIUS, DIRS, JUNCTION_HALF, LANE_WIDTH, LEFT, LIGHT_AHEAD_M, LIGHT_HEAD_M,
                                 PASS_HALF, RIGHT, STOP_BACK, STRAIGHT, left_of, right_of)
from arl.sim.road.paths import PathSet
from arl.sim.road.roadmap import RoadMap
from arl.sim.road.sidewalks import trace_sidewalks
from arl.sim.road.spec import TownSpec


def build(spec: TownSpec) -> RoadMap:
    """Lay out lanes, junctions, lights and sidewalks of ``spec``."""
    grid = _grid(spec)
    lanes = _Lanes()
    edges, lane_in = _road_lanes(spec, grid, lanes)
    _connectors(grid, lanes)
    paths = PathSet(lanes.items)
    meta = np.array(lanes.meta, dtype=object)
    is_conn = meta[:, 0].astype(bool)
    lane_turn = meta[:, 1].astype(int)
    lane_node = meta[:, 2].astype(int)
    succ, n_succ, keys = _successors(lanes)
    signals = _signals(grid, lane_in, keys, is_conn, lane_node)
    sidewalks = trace_sidewalks(grid.node_pos, grid.half, grid.arms, grid.edge_nodes, edges.length,
                                grid.signalised)
    margin = 40.0
    node_pos = grid.node_pos
    extent = (node_pos[:, 0].min() - margin, node_pos[:, 1].min() - margin,
              node_pos[:, 0].max() + margin, node_pos[:, 1].max() + margin)
    rm = RoadMap(
        spec=spec, network=lanes.network, lanes=lanes.lanes, paths=paths, is_connector=is_conn,
        lane_turn=lane_turn, lane_node=lane_node,
        lane_approach=signals.lane_approach, succ=succ, n_succ=n_succ, node_pos=node_pos,
        node_half=grid.half, node_signalised=grid.signalised, edge_nodes=grid.edge_nodes,
        edge_start=edges.start, edge_dir=edges.dir, edge_len=edges.length, edge_lanes=edges.lanes,
        approach_lane=signals.lane, approach_junction=signals.junction,
        approach_order=signals.order, junction_size=signals.junction_size,
        light_poles=signals.poles, sidewalks=sidewalks,
        extent=extent,
    )
    rm.lane_grid = _lane_grid(paths, rm.grid_cell)
    return rm


# ---- the grid graph

@dataclass
class _Grid:
    """The grid points that have a road (nodes) and the grid edges between them."""

    node_pos: np.ndarray
    arms: list[dict[int, int]]  # per node: direction (index into DIRS) -> edge id
    edge_nodes: np.ndarray  # [E, 2]
    half: np.ndarray  # half-size of each node's box
    signalised: np.ndarray


def _grid(spec: TownSpec) -> _Grid:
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
    arms: list[dict[int, int]] = [dict() for _ in used]
    edge_nodes = []
    for e, (a, b) in enumerate(grid_edges):
        d = 0 if b[0] > a[0] else 1
        arms[nid[a]][d] = e
        arms[nid[b]][d + 2] = e
        edge_nodes.append((nid[a], nid[b]))
    for n, ar in enumerate(arms):
        if len(ar) < 2:
            raise ValueError(f"town {spec.name}: node {used[n]} is a dead end")
    half = np.array([_node_half(sorted(ar)) for ar in arms])
    signalised = np.array([len(ar) >= 3 for ar in arms])
    return _Grid(node_pos, arms, np.array(edge_nodes), half, signalised)


def _node_half(arms: list[int]) -> float:
    if len(arms) >= 3:
        return JUNCTION_HALF
    if (arms[1] - arms[0]) % 2 == 1:
        return CURVE_RADIUS
    return PASS_HALF


# ---- lanes

class _Lanes:
    """Lanes in the order they are laid: each added to highway-env's network and kept as
    a PathSet item, with (is connector, turn, the node it ends at or crosses)."""

    def __init__(self):
        from highway_env.road.road import RoadNetwork  # lazy: highway-env loads when a town is first built

        self.network = RoadNetwork()
        self.items: list[tuple] = []
        self.lanes: list = []
        self.meta: list[tuple[bool, int, int]] = []

    def add(self, frm: str, to: str, item: tuple, hw_lane, meta: tuple[bool, int, int]) -> int:
        self.network.add_lane(frm, to, hw_lane)
        self.items.append(item)
        self.lanes.append(hw_lane)
        self.meta.append(meta)
        return len(self.items) - 1


@dataclass
class _Edges:
    start: np.ndarray  # centreline point at node a's box edge
    dir: np.ndarray
    length: np.ndarray  # between box edges = lane length
    lanes: np.ndarray  # [E, 2] (a->b lane, b->a lane)


def _road_lanes(spec: TownSpec, grid: _Grid, lanes: _Lanes) -> tuple[_Edges, dict[tuple[int, int], int]]:
    """One lane each way along every edge, between the boxes of its two nodes; returns the
    edges and (node, arm) -> the lane arriving at the node from that arm."""
    from highway_env.road.lane import LineType, StraightLane  # lazy, as above

    lt = (LineType.NONE, LineType.NONE)
    node_pos, half = grid.node_pos, grid.half
    E = len(grid.edge_nodes)
    edges = _Edges(np.zeros((E, 2)), np.zeros((E, 2)), np.zeros(E), np.zeros((E, 2), int))
    lane_in: dict[tuple[int, int], int] = {}
    for e, (a, b) in enumerate(grid.edge_nodes):
        pa, pb = node_pos[a], node_pos[b]
        d = (pb - pa) / np.linalg.norm(pb - pa)
        dd = int(np.argmax(DIRS @ d))
        edges.dir[e] = d
        edges.start[e] = pa + d * half[a]
        edges.length[e] = np.linalg.norm(pb - pa) - half[a] - half[b]
        if edges.length[e] < 20:
            raise ValueError(f"town {spec.name}: edge {e} too short")
        for k, (u, v, du) in enumerate(((a, b, dd), (b, a, (dd + 2) % 4))):
            vec = DIRS[du]
            s0 = node_pos[u] + vec * half[u] + right_of(vec) * LANE_WIDTH / 2
            s1 = node_pos[v] - vec * half[v] + right_of(vec) * LANE_WIDTH / 2
            li = lanes.add(f"{u}:out{du}", f"{v}:in{(du + 2) % 4}", ("line", s0, s1),
                           StraightLane(s0, s1, LANE_WIDTH, lt), (False, -1, v))
            edges.lanes[e, k] = li
            lane_in[(v, (du + 2) % 4)] = li
    return edges, lane_in


def _connectors(grid: _Grid, lanes: _Lanes) -> None:
    """Through every node, a connector from each arriving lane to each leaving one (no
    U-turns): straight across, or a quarter circle for a turn."""
    from highway_env.road.lane import CircularLane, LineType, StraightLane  # lazy, as above

    lt = (LineType.NONE, LineType.NONE)
    for n, ar in enumerate(grid.arms):
        p, h = grid.node_pos[n], grid.half[n]
        for k in ar:
            dh = (k + 2) % 4
            hv = DIRS[dh]
            e0 = p - hv * h + right_of(hv) * LANE_WIDTH / 2
            for m in ar:
                if m == k:
                    continue
                mv = DIRS[m]
                x1 = p + mv * h + right_of(mv) * LANE_WIDTH / 2
                frm, to = f"{n}:in{k}", f"{n}:out{m}"
                if m == dh:
                    lanes.add(frm, to, ("line", e0, x1), StraightLane(e0, x1, LANE_WIDTH, lt),
                              (True, STRAIGHT, n))
                    continue
                turn = LEFT if m == (dh + 1) % 4 else RIGHT
                side = -right_of(hv) if turn == LEFT else right_of(hv)
                c = p + (side - hv) * h
                r = h + LANE_WIDTH / 2 if turn == LEFT else h - LANE_WIDTH / 2
                sg = 1.0 if turn == LEFT else -1.0
                ph = math.atan2(e0[1] - c[1], e0[0] - c[0])
                hw = CircularLane(c, r, ph, ph + sg * np.pi / 2, sg > 0, LANE_WIDTH, lt)
                lanes.add(frm, to, ("arc", c, r, ph, sg), hw, (True, turn, n))


def _successors(lanes: _Lanes) -> tuple[np.ndarray, np.ndarray, list[tuple[str, str]]]:
    """The lane graph through the network's node names: a road lane's successors are the
    connectors leaving its end, a connector's the road lane it joins. Returns the
    successors ([n_lanes, 3], -1 padded), their counts and each lane's (from, to) names."""
    n_l = len(lanes.items)
    succ = -np.ones((n_l, 3), int)
    index = {id(lane): i for i, lane in enumerate(lanes.lanes)}
    keys = [None] * n_l
    for frm, tos in lanes.network.graph.items():
        for to, ls in tos.items():
            for lane in ls:
                keys[index[id(lane)]] = (frm, to)
    by_from: dict[str, list[int]] = {}
    for i, (frm, _) in enumerate(keys):
        by_from.setdefault(frm, []).append(i)
    for i, (_, to) in enumerate(keys):
        nxt = by_from.get(to, [])  # road lane -> its connectors -> the next road lane
        succ[i, : len(nxt)] = nxt
    return succ, (succ >= 0).sum(1), keys


@dataclass
class _Signals:
    lane: np.ndarray  # per approach: the road lane entering the junction
    junction: np.ndarray
    order: np.ndarray  # index of the approach within its junction's cycle
    junction_size: np.ndarray  # approaches per signalised node (0 elsewhere)
    poles: np.ndarray  # [A, 4] x, y, facing yaw, head height
    lane_approach: np.ndarray  # per lane: its approach (a connector: the one it leaves from), -1 elsewhere


def _signals(grid: _Grid, lane_in: dict, keys: list, is_conn: np.ndarray, lane_node: np.ndarray) -> _Signals:
    """Traffic-light approaches: the road lanes entering a signalised junction, each with
    its signal head at the near-right corner."""
    appr_lane, appr_junc, appr_order, poles = [], [], [], []
    junction_size = np.zeros(len(grid.arms), int)
    lane_approach = -np.ones(len(keys), int)
    for n, ar in enumerate(grid.arms):
        if not grid.signalised[n]:
            continue
        for order, k in enumerate(sorted(ar)):
            li = lane_in[(n, k)]
            a_id = len(appr_lane)
            appr_lane.append(li)
            appr_junc.append(n)
            appr_order.append(order)
            lane_approach[li] = a_id
            kv = DIRS[k]
            pos = grid.node_pos[n] + kv * (grid.half[n] + STOP_BACK - LIGHT_AHEAD_M) + left_of(kv) * 4.7
            poles.append((pos[0], pos[1], math.atan2(kv[1], kv[0]), LIGHT_HEAD_M))
        junction_size[n] = len(ar)
    for i in np.nonzero(is_conn)[0]:
        frm = keys[i][0]
        lane_approach[i] = lane_approach[lane_in[(lane_node[i], int(frm.split(":in")[1]))]]
    return _Signals(np.array(appr_lane, int), np.array(appr_junc, int), np.array(appr_order, int), junction_size,
                    np.array(poles, np.float32).reshape(-1, 4), lane_approach)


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
