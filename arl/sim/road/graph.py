"""Shortest paths over the lane graph (a lane's successors are ``RoadMap.succ``), which
route planning and the benchmark's town diameter both need."""

from __future__ import annotations

import heapq


def lane_distances(rm, start: int) -> tuple[dict[int, float], dict[int, int]]:
    """Dijkstra from lane ``start``: for every reachable lane the distance from the start
    of ``start`` to its own start (the lengths of the lanes before it), and the lane
    before it on that shortest path (-1 for ``start``)."""
    plen = rm.paths.length
    dist = {start: 0.0}
    prev = {start: -1}
    heap = [(0.0, start)]
    while heap:
        d, lane = heapq.heappop(heap)
        if d > dist[lane]:
            continue
        for nxt in rm.succ[lane, : rm.n_succ[lane]]:
            nd, nxt = d + plen[lane], int(nxt)
            if nxt not in dist or nd < dist[nxt]:
                dist[nxt], prev[nxt] = nd, lane
                heapq.heappush(heap, (nd, nxt))
    return dist, prev
