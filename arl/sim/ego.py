"""The ego car: a kinematic bicycle driven by the contract's (steer, throttle, brake).

Policies produce that same action, so the expert, the random policy and an external
agent all drive the ego through one code path. ``steer > 0`` turns right (CARLA's and
the contract's convention), i.e. a negative front-wheel angle in our counter-clockwise
frame.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

LENGTH, WIDTH, WHEELBASE = 4.5, 1.9, 2.8
MAX_STEER = 0.6  # rad at the front wheels for |steer| = 1
A_MAX, B_MAX, V_MAX, ROLLING = 4.0, 8.0, 25.0, 0.15
TARGET_SPEED = 20 / 3.6


class EgoCar:
    """State (x, y, yaw, v) of the car centre; ``step`` integrates one frame."""

    length, width = LENGTH, WIDTH

    def __init__(self, x=0.0, y=0.0, yaw=0.0, v=0.0):
        self.x, self.y, self.yaw, self.v = x, y, yaw, v

    def step(self, steer: float, throttle: float, brake: float, dt: float) -> None:
        steer = min(1.0, max(-1.0, steer))
        throttle = min(1.0, max(0.0, throttle))
        brake = min(1.0, max(0.0, brake))
        delta = -steer * MAX_STEER
        acc = throttle * A_MAX * (1 - self.v / V_MAX) - brake * B_MAX - (ROLLING if self.v > 0 else 0.0)
        v = max(0.0, self.v + acc * dt)
        beta = math.atan(0.5 * math.tan(delta))
        vm = 0.5 * (self.v + v)
        self.x += vm * math.cos(self.yaw + beta) * dt
        self.y += vm * math.sin(self.yaw + beta) * dt
        self.yaw = (self.yaw + vm / (WHEELBASE / 2) * math.sin(beta) * dt + math.pi) % (2 * math.pi) - math.pi
        self.v = v


class RandomPolicy:
    """Ornstein-Uhlenbeck steer and pedal processes: smooth, but it wanders off the
    lane, over sidewalks and into things, which is what the random-policy data is for."""

    def __init__(self, rng: np.random.Generator, dt: float, theta: float = 0.6, sigma: float = 0.6):
        self.rng, self.dt, self.theta, self.sigma = rng, dt, theta, sigma
        self.steer, self.pedal = 0.0, 0.3

    def act(self) -> np.ndarray:
        r = self.rng.standard_normal(2) * math.sqrt(self.dt)
        self.steer += -self.theta * self.steer * self.dt + self.sigma * r[0]
        self.pedal += self.theta * (0.35 - self.pedal) * self.dt + self.sigma * r[1]
        self.steer = min(1.0, max(-1.0, self.steer))
        self.pedal = min(1.0, max(-1.0, self.pedal))
        return np.array([self.steer, max(0.0, self.pedal), max(0.0, -self.pedal)], np.float32)


def pure_pursuit_steer(car: EgoCar, tx: float, ty: float) -> float:
    """Contract steer towards target point (tx, ty), from the rear axle."""
    rx = car.x - math.cos(car.yaw) * WHEELBASE / 2
    ry = car.y - math.sin(car.yaw) * WHEELBASE / 2
    dx, dy = tx - rx, ty - ry
    ld = max(1.0, math.hypot(dx, dy))
    alpha = math.atan2(dy, dx) - car.yaw
    delta = math.atan2(2 * WHEELBASE * math.sin(alpha), ld)
    return min(1.0, max(-1.0, -delta / MAX_STEER))


def speed_control(v: float, v_des: float, need_decel: float = 0.0) -> tuple[float, float]:
    """(throttle, brake) for a desired speed: proportional on acceleration, at least the
    deceleration ``need_decel`` that stops in the gap ahead, and the brake held at
    standstill so the car does not creep into what it stopped for."""
    if v_des < 0.05 and v < 0.5:
        return 0.0, 1.0
    a_des = max(-B_MAX, min(A_MAX, 1.5 * (v_des - v)))
    if need_decel > 0:
        a_des = max(-B_MAX, min(a_des, -need_decel))
    if a_des >= 0:
        return min(0.8, (a_des + ROLLING) / (A_MAX * (1 - v / V_MAX))), 0.0
    return 0.0, min(1.0, -a_des / B_MAX)


class Route:
    """A lane sequence with one arc-length coordinate running along all of it."""

    def __init__(self, rm, lanes: list[int], start_s: float, end_s: float):
        self.rm = rm
        self.lanes = np.asarray(lanes, np.int64)
        lengths = rm.paths.length[self.lanes]
        self.offset = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
        self.lane_off = np.full(rm.n_lanes, -1e9)
        self.lane_off[self.lanes] = self.offset
        self.index_of = {int(lane): k for k, lane in enumerate(self.lanes)}
        self.start = float(start_s)
        self.end = float(self.offset[-1] + end_s)
        self._off = self.offset.tolist()

    @property
    def length(self) -> float:
        return self.end - self.start

    def point(self, p: float) -> tuple[float, float, float]:
        k = max(0, min(len(self._off) - 1, bisect.bisect_right(self._off, p) - 1))
        return self.rm.paths.pose1(int(self.lanes[k]), p - self._off[k])


def plan_route(rm, start_lane: int, start_s: float, rng: np.random.Generator,
               min_m: float, goal_lane: int | None = None) -> Route:
    """Shortest lane path to a goal: ``goal_lane``, or a random road lane whose middle is
    at least ``min_m`` along the road (a goal within ``min_m + 150`` m when one exists,
    so that short-route tests stay short)."""
    from arl.sim.road.graph import lane_distances

    plen = rm.paths.length
    dist, prev = lane_distances(rm, start_lane)
    if goal_lane is None:
        ahead = {k: d + plen[k] / 2 - start_s for k, d in dist.items() if not rm.is_connector[k] and k != start_lane}
        ok = sorted(k for k, d in ahead.items() if min_m <= d <= min_m + 150)
        if not ok:
            ok = [max(ahead, key=ahead.get)]
        goal_lane = int(ok[int(rng.integers(len(ok)))])
    lanes = [goal_lane]
    while prev[lanes[-1]] != -1:
        lanes.append(prev[lanes[-1]])
    return Route(rm, lanes[::-1], start_s, plen[goal_lane] / 2)


class Expert:
    """Rule-based autopilot: pure pursuit along the route, and a speed that lets it stop
    for red (and stoppable yellow) lights, busy junctions, and vehicles or walkers on
    its path. It returns the contract action, like any other agent."""

    def __init__(self, target_speed: float = TARGET_SPEED, turn_speed: float = 4.5, decel: float = 2.5,
                 wander_m: float = 0.15, wander_tau_s: float = 3.0, dt: float = 0.05):
        self.target_speed, self.turn_speed, self.decel = target_speed, turn_speed, decel
        # The expert aims at a point that drifts slowly across its lane (an Ornstein-Uhlenbeck
        # offset, std ``wander_m``, at most twice that), as a human or CARLA's autopilot
        # does: a perfectly centred car would have psi = 0 on every straight, leaving
        # nothing to learn there. Small enough that psi on a straight (about
        # atan(offset / 5 m)) stays inside the straight regime (|psi| <= 0.1 rad), so the
        # left and right regimes hold bends and turns only. Its recorded action is the
        # one it executes.
        self.wander_m, self.wander_tau_s, self.dt = wander_m, wander_tau_s, dt
        self.offset, self.rng = 0.0, np.random.default_rng(0)

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.offset = float(rng.normal(0.0, self.wander_m)) if self.wander_m > 0 else 0.0

    def _wander(self) -> float:
        if self.wander_m <= 0:
            return 0.0
        a = self.dt / self.wander_tau_s
        self.offset += -a * self.offset + self.wander_m * math.sqrt(2 * a) * float(self.rng.normal())
        return max(-2 * self.wander_m, min(2 * self.wander_m, self.offset))

    def act(self, w) -> np.ndarray:
        from arl.sim.scene import GREEN, YELLOW

        car, rm, route = w.car, w.rm, w.route
        p, k = w.route_pos, w.route_i
        v = car.v
        tx, ty, tyaw = route.point(p + min(7.0, max(3.5, 2.5 + 0.6 * v)))
        off = self._wander()
        steer = pure_pursuit_steer(car, tx - off * math.sin(tyaw), ty + off * math.cos(tyaw))

        lanes = route.lanes
        ahead = [int(lanes[j]) for j in range(k, min(k + 3, len(lanes)))]
        front = p + LENGTH / 2
        v_free = self.target_speed
        for j, lane in enumerate(ahead):
            if rm.is_connector[lane] and rm.lane_turn[lane] != 0 and route.offset[k + j] - front < 10.0:
                v_free = min(v_free, self.turn_speed)
        gap = route.end - front + LENGTH / 2
        gap = min(gap, self._path_gap(w, ahead, k, front))
        for j, lane in enumerate(ahead[:2]):
            light = rm.lane_approach[lane]
            if light < 0 or rm.is_connector[lane]:
                continue
            d = route.offset[k + j] + rm.stop_s(lane) - front
            if d < -0.5:
                continue
            st = w.lights.state[light]
            stop = st != GREEN and not (st == YELLOW and d < v * v / (2 * 4.0))
            if not stop and d > v * v / 12.0:
                occ = w.npc_occupancy[rm.lane_node[lane]]
                stop = occ.sum() - occ[rm.approach_order[light]] > 0
            if stop:
                gap = min(gap, d - 0.3)
        v_des = min(v_free, math.sqrt(2 * self.decel * max(0.0, gap)))
        if gap < 0.3:
            v_des = 0.0
        throttle, brake = speed_control(v, v_des, v * v / (2 * max(gap, 0.1)) if v > v_des else 0.0)
        return np.array([steer, throttle, brake], np.float32)

    @staticmethod
    def _path_gap(w, ahead, k, front) -> float:
        """Along-route distance from the ego's front to the nearest thing on its path,
        minus a safety margin (3 m for vehicles, 3.5 m for walkers)."""
        t, peds, route = w.traffic, w.peds, w.route
        nv, np_ = w.near_vehicles, w.near_walkers
        if len(nv) + len(np_) == 0:
            return math.inf
        xs = np.concatenate([t.x[nv], peds.x[np_]])
        ys = np.concatenate([t.y[nv], peds.y[np_]])
        # a walker out on the road is given the whole road's width: it is on its way
        half_len = np.concatenate([t.length[nv] / 2, np.full(len(np_), 0.3)])
        reach = np.concatenate([t.width[nv] / 2, np.where(peds.crossing[np_], 3.0, 0.3)]) + WIDTH / 2 + 0.4
        margin = np.concatenate([np.full(len(nv), 3.0), np.full(len(np_), 3.5)])
        best = math.inf
        paths = w.rm.paths
        for j, lane in enumerate(ahead):
            s, lat = paths.local_one(lane, xs, ys)
            d = route.offset[k + j] + s - half_len - front - margin
            on = (s >= -2.0) & (s <= paths.length[lane] + 2.0) & (np.abs(lat) < reach) & (d > -margin - 1.0)
            if on.any():
                best = min(best, float(d[on].min()))
        return best
