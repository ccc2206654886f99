"""Sidewalks: closed loops of pieces around every block and around the town, with the
crosswalks where they cross the road at signalised junctions."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from arl.sim.road.layout import CROSSWALK_SIGMA, DIRS, SIDEWALK_OFFSET, left_of, right_of
from arl.sim.road.paths import PathSet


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


def trace_sidewalks(node_pos, half, arms, edge_nodes, edge_len, signalised) -> Sidewalks:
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
            a = p + v1 * h + left_of(v1) * o
            b = p + v2 * h + right_of(v2) * o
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
            s0 = node_pos[u] + vec * half[u] + right_of(vec) * o
            s1 = node_pos[v] - vec * half[v] + right_of(vec) * o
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
