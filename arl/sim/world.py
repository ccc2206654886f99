"""One simulated town with its traffic, walkers, lights and ego car.

The world owns the clock and the order of updates within a frame: the ego applies its
action, then lights, walkers and NPCs move (NPCs see the ego where it now is), then
labels are read off the new state. Everything random draws from one generator seeded by
``reset(seed)``, in a fixed order, so a seed fixes the whole episode.
"""

from __future__ import annotations

import math

import numpy as np

from arl.config import ConfigError
from arl.registry import PluginError, registry
from arl.sim import labels as L
from arl.sim.ego import Expert, EgoCar, RandomPolicy, check_human, plan_route
from arl.sim.lights import Lights
from arl.sim.pedestrians import Pedestrians
from arl.sim.road import LANE_WIDTH, RoadMap, TownSpec
from arl.sim.road.graph import lane_distances
from arl.sim.scene import RED, FrameState, StaticScene
from arl.sim.towns import roadmap, solid_raster, static_scene
from arl.sim.traffic import Traffic
from arl.words import ACTION_KEYS

TURN_COMMAND = {0: "straight", 1: "left", 2: "right"}
KINDS = ("vehicle", "pedestrian", "static")
_NONE = np.zeros(0, np.int64)


class ActionError(ValueError):
    """An action the car cannot take; the message names the value."""


def check_action(action) -> np.ndarray:
    """(steer, throttle, brake) as three finite floats, from a sequence or a dict of them.

    Out-of-range values are clipped by the car, but a NaN or an infinity is refused: a NaN
    steer would survive ``np.clip`` and become full left lock, a NaN throttle zero."""
    if isinstance(action, dict):
        missing = [k for k in ACTION_KEYS if k not in action]
        if missing:
            raise ActionError(f"action {action!r}: no {', '.join(missing)} (expected {', '.join(ACTION_KEYS)})")
    values = [action[k] for k in ACTION_KEYS] if isinstance(action, dict) else action
    try:
        a = np.asarray(values, np.float64)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != (3,):
        raise ActionError(f"action {action!r}: expected three numbers ({', '.join(ACTION_KEYS)})")
    if not np.isfinite(a).all():
        bad = ", ".join(f"{k}={v}" for k, v in zip(ACTION_KEYS, a.tolist()) if not math.isfinite(v))
        raise ActionError(f"action: {bad} is not a finite number ({', '.join(ACTION_KEYS)} must be)")
    return a


def check_lookahead(metres) -> float:
    """The look-ahead distance of psi, or a one-line error naming its config key."""
    if isinstance(metres, bool) or not isinstance(metres, (int, float)) or not metres > 0:
        raise ConfigError(f"lookahead_m: the look-ahead distance of psi must be > 0 metres, not {metres!r}")
    return float(metres)


def resolve_town(town) -> TownSpec:
    """A TownSpec from a spec or a town plugin's name (the ``arl.towns`` registry); a
    plugin whose spec is not a TownSpec, or is named otherwise, is one line naming it."""
    if isinstance(town, TownSpec):
        return town

    spec = registry("towns").get(town)()
    if not isinstance(spec, TownSpec):
        raise PluginError(f"{registry('towns').origin(town)}: returned {type(spec).__name__}, not a TownSpec")
    if spec.name != town:
        raise PluginError(f"{registry('towns').origin(town)}: its TownSpec is named '{spec.name}'; "
                          f"a town's spec name must be its registered name")
    return spec


class World:
    """``World(town, traffic)``; then ``reset(seed)`` and ``step(action)`` -> labels.

    ``vehicles`` / ``walkers`` override the preset's counts. ``route_min_m`` is the
    shortest route a random goal may give; ``command_m`` how far before a junction the
    turn command is announced; ``light_timing`` = (green, yellow, all-red) seconds per
    approach (a junction cycles through its approaches in turn); ``lookahead_m`` how
    far along the route ahead lies the point that psi (``relative_angle``) aims at;
    ``expert`` the expert's human-like behaviours (``arl.words.HUMAN_OPTIONS``: its
    reaction and start delays, its steering noise), all off unless given.
    """

    def __init__(self, town="town01", traffic: str = "regular", *, vehicles: int | None = None,
                 walkers: int | None = None, route_min_m: float = 300.0, jaywalk_rate: float = 0.002,
                 dt: float = 0.05, command_m: float = 20.0, light_timing: tuple = (8.0, 2.0, 2.0),
                 lookahead_m: float = L.LOOKAHEAD_M, expert: dict | None = None):
        self.lookahead_m = check_lookahead(lookahead_m)
        self.spec = resolve_town(town)
        self.rm: RoadMap = roadmap(self.spec)
        presets = self.spec.presets()
        if traffic not in presets:
            raise ConfigError(f"traffic: town {self.spec.name} has no traffic '{traffic}'; "
                              f"its presets: {', '.join(presets)}")
        nv, nw = presets[traffic]
        self.traffic_name = traffic
        self.dt, self.route_min_m, self.command_m = dt, route_min_m, command_m
        self.lights = Lights(self.rm, *light_timing)
        self.traffic = Traffic(self.rm, nv if vehicles is None else vehicles)
        self.peds = Pedestrians(self.rm, nw if walkers is None else walkers, jaywalk_rate)
        self.expert = Expert(dt=dt, **check_human(dict(expert or {})))
        self.solid = solid_raster(self.rm)
        self.lane_light = np.where(self.rm.is_connector, -1, self.rm.lane_approach)
        self.n_nodes = len(self.rm.node_pos)
        self.occ_width = max(1, int(self.rm.junction_size.max()))
        self._static: StaticScene | None = None

    @property
    def static(self) -> StaticScene:
        if self._static is None:
            self._static = static_scene(self.rm)
        return self._static

    def check_route(self, route, key: str = "route") -> tuple[int, float, int] | None:
        """``route`` as (start lane, start s, goal lane) of this town, or a one-line
        ConfigError naming ``key`` and the value (None: a random route)."""
        if route is None:
            return None
        try:
            lane, s0, goal = route
            ok = all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) for v in route)
        except (TypeError, ValueError):
            ok = False
        if not ok or not (float(lane).is_integer() and float(goal).is_integer()):
            raise ConfigError(f"{key}: {route!r} is not (start lane, start s, goal lane)")
        rm, lane, s0, goal = self.rm, int(lane), float(s0), int(goal)
        n = len(rm.paths.length)
        for what, value in (("start lane", lane), ("goal lane", goal)):
            if not 0 <= value < n:
                raise ConfigError(f"{key}: {route!r}: {what} {value} is not a lane of {self.spec.name} (0..{n - 1})")
        if not 0 <= s0 <= rm.paths.length[lane]:
            raise ConfigError(f"{key}: {route!r}: start s {s0} is not on lane {lane} "
                              f"(0..{rm.paths.length[lane]:.1f} m)")

        if goal not in lane_distances(rm, lane)[0]:
            raise ConfigError(f"{key}: {route!r}: goal lane {goal} cannot be reached from lane {lane}")
        return lane, s0, goal

    def reset(self, seed: int, route: tuple[int, float, int] | None = None) -> dict:
        """Start an episode; ``route`` = (start lane, start s, goal lane) fixes the route
        (checked before anything changes: a refused one leaves the world as it was)."""
        route = self.check_route(route)
        rng = np.random.default_rng(seed)
        self.rng = rng
        rm = self.rm
        self.t = 0.0
        self.lights.reset(rng)
        self.lights.update(0.0)
        if route is None:
            road = np.nonzero(~rm.is_connector)[0]
            lane = int(rng.choice(road))
            s0 = float(rng.uniform(5.0, rm.paths.length[lane] - 15.0))
            self.route = plan_route(rm, lane, s0, rng, self.route_min_m)
        else:
            lane, s0, goal = route
            self.route = plan_route(rm, int(lane), float(s0), rng, 0.0, int(goal))
        x, y, yaw = rm.paths.pose1(lane, s0)
        self.car = EgoCar(x, y, yaw, 0.0)
        self.random_policy = RandomPolicy(np.random.default_rng(rng.integers(2**63)), self.dt)
        self.expert.reset(np.random.default_rng(rng.integers(2**63)))
        self.traffic.reset(rng, (x, y))
        # NPCs and ego for the walkers: x, y, v, yaw (set every step), half length and width
        self._movers = np.zeros((6, self.traffic.n + 1))
        self._movers[4:, :-1] = self.traffic.length / 2, self.traffic.width / 2
        self._movers[4:, -1] = self.car.length / 2, self.car.width / 2
        self.peds.reset(rng)
        self.route_i, self.route_pos, self.ego_lane, self.ego_s = 0, s0, lane, s0
        self.route_dist, self._on_lane, self._lat = 0.0, True, 0.0
        self.collisions = dict.fromkeys(KINDS, 0)
        self._touching = dict.fromkeys(KINDS, False)
        self.red_crossed = 0
        self.lights_passed = 0
        self._armed_light = -1
        self.npc_occupancy = self.traffic.occupancy(self.n_nodes, self.occ_width)
        self.last_action = np.zeros(3, np.float32)
        self._find_near()
        self.labels = self._labels(dict.fromkeys(KINDS, False))
        return self.labels

    def expert_action(self) -> np.ndarray:
        return self.expert.act(self)

    def random_action(self) -> np.ndarray:
        return self.random_policy.act()

    def step(self, action) -> dict:
        """One frame under ``action``: (steer, throttle, brake), or a dict of them."""
        a = check_action(action)
        self.last_action = a.astype(np.float32)
        car, dt = self.car, self.dt
        car.step(float(a[0]), float(a[1]), float(a[2]), dt)
        self.t += dt
        self._localise()
        state = self.lights.update(self.t)
        ego = (car.x, car.y, car.yaw, car.v, car.length, car.width, self.ego_lane if self._on_lane else -1, self.ego_s)
        t = self.traffic
        buf = self._movers
        buf[0, :-1], buf[1, :-1], buf[2, :-1], buf[3, :-1] = t.x, t.y, t.v, t.yaw
        buf[:4, -1] = car.x, car.y, car.v, car.yaw
        self.peds.step(dt, buf)
        ped_lane, ped_s = self.peds.road_obstacles()
        t.step(dt, state, ego, ped_lane, ped_s, self._occupancy_with_ego())
        self.npc_occupancy = t.occupancy(self.n_nodes, self.occ_width)
        self._find_near()
        self._count_lights(state)
        self.labels = self._labels(self._collisions())
        return self.labels

    def _occupancy_with_ego(self) -> np.ndarray:
        """NPC junction occupancy plus the ego once past a stop line, so that NPCs of
        other approaches wait for it as they wait for each other."""
        rm, lane = self.rm, self.ego_lane
        appr = rm.lane_approach[lane] if self._on_lane else -1
        if appr < 0:
            return self.npc_occupancy
        past_line = not rm.is_connector[lane] and self.ego_s + self.car.length / 2 > rm.stop_s(lane)
        if not (rm.is_connector[lane] or past_line):
            return self.npc_occupancy
        occ = self.npc_occupancy.copy()
        occ[rm.lane_node[lane], rm.approach_order[appr]] += 1
        return occ

    def _find_near(self, radius: float = 30.0) -> None:
        """Indices of the vehicles and walkers within ``radius`` (L1) of the ego: the
        only ones that labels, collisions and the expert need to look at."""
        car, t, p = self.car, self.traffic, self.peds
        self.near_vehicles = np.nonzero(np.abs(t.x - car.x) + np.abs(t.y - car.y) < radius)[0] if t.n else _NONE
        self.near_walkers = np.nonzero(np.abs(p.x - car.x) + np.abs(p.y - car.y) < radius)[0] if p.n else _NONE

    # -- where the ego is --------------------------------------------------------------
    def _localise(self) -> None:
        """Ego lane and route position; the route's own lanes are tried first so that
        overlapping connectors at a junction resolve to the one being driven."""
        rm, car, route = self.rm, self.car, self.route
        paths = rm.paths
        n = len(route.lanes)
        for k in range(self.route_i, min(self.route_i + 2, n)):
            lane = int(route.lanes[k])
            s, lat = paths.local1(lane, car.x, car.y)
            if -0.5 <= s <= paths.length[lane] + (0.5 if k == n - 1 else 0.0) and abs(lat) < LANE_WIDTH / 2:
                self.route_i, self.ego_lane, self.ego_s, self._lat = k, lane, s, lat
                self._on_lane = True
                self.route_pos = max(self.route_pos, route.offset[k] + s)
                self.route_dist = abs(lat)
                return
        cand = rm.lanes_near(car.x, car.y)
        self._on_lane = False
        self.ego_lane, self.ego_s, self._lat = -1, 0.0, math.inf
        if len(cand):
            s, lat = paths.local(cand, car.x, car.y)
            inside = (s >= -0.5) & (s <= paths.length[cand] + 0.5)
            _, _, yaw = paths.pose(cand, np.clip(s, 0, paths.length[cand]))
            wrong_way = np.abs(L.lane_angle(yaw, car.yaw)) > math.pi / 2
            score = np.where(inside, np.abs(lat) + 3.0 * wrong_way, np.inf)
            j = int(np.argmin(score))
            if np.isfinite(score[j]):
                self.ego_lane, self.ego_s, self._lat = int(cand[j]), float(s[j]), float(lat[j])
                self._on_lane = abs(self._lat) < LANE_WIDTH / 2 + 0.5
                k = route.index_of.get(self.ego_lane)
                if k is not None and k >= self.route_i:
                    self.route_i = k
                    self.route_pos = max(self.route_pos, route.offset[k] + self.ego_s)
        self.route_dist = self._distance_to_route()

    def _distance_to_route(self) -> float:
        car, paths, route = self.car, self.rm.paths, self.route
        lanes = route.lanes
        s, lat = paths.local(lanes, car.x, car.y)
        s_c = np.clip(s, 0, paths.length[lanes])
        x, y, _ = paths.pose(lanes, s_c)
        return float(np.min(np.hypot(x - car.x, y - car.y)))

    def _lanes_ahead(self) -> list[int]:
        if self.ego_lane < 0:
            return []
        k = self.route.index_of.get(self.ego_lane)
        if k is not None and k + 1 < len(self.route.lanes):
            return [self.ego_lane, int(self.route.lanes[k + 1])]
        succ = self.rm.succ[self.ego_lane, : self.rm.n_succ[self.ego_lane]]
        return [self.ego_lane] + [int(x) for x in succ]

    # -- infractions -------------------------------------------------------------------
    def _count_lights(self, state) -> None:
        """A light is passed when the ego's front bumper crosses its stop line (or the
        ego turns up in its junction); it is run if it was red at that moment."""
        rm = self.rm
        lane = self.ego_lane
        if lane >= 0 and not rm.is_connector[lane] and self.lane_light[lane] >= 0:
            if self.ego_s + self.car.length / 2 < rm.stop_s(lane):
                self._armed_light = int(self.lane_light[lane])
                return
        if self._armed_light >= 0:
            crossed = (lane >= 0 and rm.lane_approach[lane] == self._armed_light)
            if crossed:
                self.lights_passed += 1
                self.red_crossed += int(state[self._armed_light] == RED)
            self._armed_light = -1

    def _collisions(self) -> dict:
        car, t = self.car, self.traffic
        box = (car.x, car.y, car.yaw, car.length / 2, car.width / 2)
        hit = dict.fromkeys(KINDS, False)
        if len(self.near_vehicles):
            nv = self.near_vehicles
            near = nv[np.abs(t.x[nv] - car.x) + np.abs(t.y[nv] - car.y) < 8.0]
            if len(near):
                b = np.stack([t.x[near], t.y[near], t.yaw[near], t.length[near] / 2, t.width[near] / 2], 1)
                hit["vehicle"] = bool(L.obb_overlap(box, b).any())
        p = self.peds
        if len(self.near_walkers):
            near = self.near_walkers
            if len(near):
                hit["pedestrian"] = L.hits_pedestrian(box, p.x[near], p.y[near])
        x0, y0 = self.rm.extent[:2]
        hit["static"] = L.hits_static(box, self.solid, x0, y0, 0.25)
        for k in KINDS:
            if hit[k] and not self._touching[k]:
                self.collisions[k] += 1
            self._touching[k] = hit[k]
        return hit

    # -- labels ------------------------------------------------------------------------
    def command(self) -> str:
        rm, route, k = self.rm, self.route, self.route_i
        for j in range(k, min(k + 2, len(route.lanes))):
            lane = int(route.lanes[j])
            if rm.is_connector[lane] and rm.node_signalised[rm.lane_node[lane]]:
                if j == k or route.offset[j] - self.route_pos < self.command_m:
                    return TURN_COMMAND[int(rm.lane_turn[lane])]
        return "follow"

    def _labels(self, hit: dict) -> dict:
        """The four affordances, speed, command and collision, and every other label the
        world knows (meta.json keeps those under ``labels``; frames, signs and units in
        docs/conventions.md). A distance is null (None) when nothing is within
        ``labels.RANGE_M``; ``lane`` is -1 and ``lane_offset`` null off every lane."""
        car, t, rm, p = self.car, self.traffic, self.rm, self.peds
        ego = (car.x, car.y, car.yaw)
        lane = self.ego_lane if self._on_lane else -1
        ahead = self._lanes_ahead() if lane >= 0 else []
        tx, ty, _ = self.route.point(self.route_pos + self.lookahead_m)
        nv, nw = self.near_vehicles, self.near_walkers
        walker = L.pedestrian_distance(rm.paths, ahead, ego, p.x[nw], p.y[nw])
        vehicle = L.vehicle_distance(ego, ahead, t.x[nv], t.y[nv], t.lane[nv]) if t.n else None
        light = L.light_ahead(ego, lane, self.lane_light, rm.light_poles)
        lane_yaw = None
        if self.ego_lane >= 0:
            s = min(max(self.ego_s, 0.0), rm.paths.length[self.ego_lane])
            lane_yaw = rm.paths.pose1(self.ego_lane, s)[2]
        kinds = [k for k in KINDS if hit[k]]
        done = self.route_pos >= self.route.end - 2.0
        return {
            "pedestrian_hazard": L.hazard(walker),
            "vehicle_hazard": L.hazard(vehicle),
            "red_light": L.red_light(light, self.lights.state),
            "relative_angle": L.relative_angle(ego, tx, ty),
            "speed": float(car.v),
            "command": self.command(),
            "collision": bool(kinds),
            "time_s": float(self.t),
            "lane_angle": None if lane_yaw is None else float(L.lane_angle(lane_yaw, car.yaw)),
            "lane_offset": -float(self._lat) if lane >= 0 else None,
            "pose": {"x": float(car.x), "y": float(car.y), "yaw": float(car.yaw)},
            "pedestrian_distance": walker,
            "vehicle_distance": vehicle,
            "light_distance": None if light is None else light[1],
            "light_state": "none" if light is None else L.LIGHT_STATES[int(self.lights.state[light[0]])],
            "lane": int(lane),
            "collision_kinds": kinds,
            "route_progress": float(min(1.0, max(0.0, (self.route_pos - self.route.start) / self.route.length))),
            "route_completed": bool(done),
            "distance_from_route": float(self.route_dist),
        }

    @property
    def infractions(self) -> dict:
        return {"collisions": dict(self.collisions), "red_lights_crossed": self.red_crossed,
                "lights_passed": self.lights_passed}

    def frame_state(self) -> FrameState:
        car, t, p = self.car, self.traffic, self.peds
        veh = np.stack([t.x, t.y, t.yaw, t.length, t.width, t.height], 1).astype(np.float32) if t.n \
            else np.zeros((0, 6), np.float32)
        ped = np.stack([p.x, p.y, p.yaw], 1).astype(np.float32) if p.n else np.zeros((0, 3), np.float32)
        return FrameState(
            ego=np.array([car.x, car.y, car.yaw, car.v, car.length], np.float32),
            vehicles=veh,
            vehicle_kind=t.kind.copy() if t.n else np.zeros(0, np.int32),
            vehicle_color=t.color.copy() if t.n else np.zeros((0, 3), np.uint8),
            pedestrians=ped,
            pedestrian_color=p.color.copy() if p.n else np.zeros((0, 3), np.uint8),
            light_state=self.lights.state.astype(np.int8).copy(),
            time_s=float(self.t),
            extras={"ego_width": float(car.width), "steer": float(self.last_action[0])},
        )
