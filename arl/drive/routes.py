"""The benchmark's fixed routes: 25 per town, the same on every machine and run.

NoCrash asks for start and goal at least 1000 m apart in Town01 and 500 m in Town02.
Our towns have CARLA's road lengths (town01 2.9 km, town02 1.5 km), but a route here is
the shortest lane path to the goal, and the longest of those (the town's diameter along
its lanes) is only 974 m in town01 and 669 m in town02: 1000 m cannot be had. So the
minimum is scaled to what each town can give: ``MIN_FRACTION`` (0.7) of its diameter,
682 m in town01 and 468 m in town02 (NoCrash's 500 m, nearly). The same rule serves any
town plugin.

Routes are drawn on the fly from the town's road map with a fixed seed rather than
stored: the draw depends only on the map, so it is as fixed as a file would be and
cannot go stale when a town changes. Each route is (start lane, start s, goal lane),
the form ``TownEnv.reset(options={"route": ...})`` takes.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from arl.config import ConfigError
from arl.sim.ego import plan_route
from arl.sim.road.graph import lane_distances
from arl.sim.towns import roadmap
from arl.sim.world import resolve_town
from arl.words import ROUTES_PER_TOWN

MIN_FRACTION = 0.7
ROUTE_SEED = 2020  # the paper's year; changing it changes every benchmark number


def diameter_m(rm) -> float:
    """Longest shortest route from a lane's start to a lane's middle (one Dijkstra per lane)."""
    plen = rm.paths.length
    road = [int(x) for x in np.nonzero(~rm.is_connector)[0]]
    longest = 0.0
    for a in road:
        dist, _ = lane_distances(rm, a)
        longest = max(longest, max(dist[b] + plen[b] / 2 for b in road if b != a and b in dist))
    return float(longest)


@lru_cache(maxsize=8)
def town_routes(town: str) -> tuple[tuple[int, float, int, float], ...]:
    """(start lane, start s, goal lane, length m) of the town's 25 routes."""
    rm = roadmap(resolve_town(town))
    longest = diameter_m(rm)
    need = MIN_FRACTION * longest
    rng = np.random.default_rng(ROUTE_SEED)
    road = np.nonzero(~rm.is_connector)[0]
    routes: list[tuple[int, float, int, float]] = []
    starts: set[int] = set()
    for _ in range(10_000):
        lane = int(rng.choice(road))
        if lane in starts:  # spread the routes over the town
            continue
        s0 = round(float(rng.uniform(5.0, rm.paths.length[lane] - 15.0)), 1)
        goals = [int(g) for g in road if g != lane]
        goal = goals[int(rng.integers(len(goals)))]
        route = plan_route(rm, lane, s0, rng, 0.0, goal)
        if route.length >= need:
            routes.append((lane, s0, goal, round(route.length, 1)))
            starts.add(lane)
            if len(routes) == ROUTES_PER_TOWN:
                return tuple(routes)
    raise ConfigError(f"town {town}: found only {len(routes)} routes of at least {need:.0f} m")


def select_routes(town: str, routes: int = ROUTES_PER_TOWN, route: int | None = None) -> list[int]:
    """Indices of the routes to drive: the first ``routes``, or the one ``route``."""
    if route is not None:
        if not 0 <= int(route) < ROUTES_PER_TOWN:
            raise ConfigError(f"route: {town} has routes 0..{ROUTES_PER_TOWN - 1}, not {route}")
        return [int(route)]
    if not 1 <= int(routes) <= ROUTES_PER_TOWN:
        raise ConfigError(f"routes: must be 1..{ROUTES_PER_TOWN}, not {routes}")
    return list(range(int(routes)))


def route_spec(town: str, index: int, max_route_m: float | None = None) -> tuple[int, float, int]:
    """Route ``index`` as the env takes it; with ``max_route_m``, cut at the first road
    lane whose middle is that far along (short episodes for tests and training checks)."""
    lane, s0, goal, _ = town_routes(town)[index]
    if max_route_m is None:
        return lane, s0, goal

    rm = roadmap(resolve_town(town))
    route = plan_route(rm, lane, s0, np.random.default_rng(0), 0.0, goal)
    for k, nxt in enumerate(route.lanes[1:], 1):
        if not rm.is_connector[nxt] and route.offset[k] + rm.paths.length[nxt] / 2 - s0 >= max_route_m:
            return lane, s0, int(nxt)
    return lane, s0, goal
