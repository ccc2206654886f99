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

from arl.config import ConfigError
from arl.sim.road.graph import lane_distances
from arl.sim.scene import GREEN, YELLOW
from arl.words import HUMAN_OPTIONS  # noqa: F401  (re-exported: the expert's keywords and their ranges)

LENGTH, WIDTH, WHEELBASE = 4.5, 1.9, 2.8
MAX_STEER = 0.6  # rad at the front wheels for |steer| = 1
A_MAX, B_MAX, V_MAX, ROLLING = 4.0, 8.0, 25.0, 0.15
TARGET_SPEED = 20 / 3.6
HOLD_MPS = 0.5  # slower than this, a car that wants to stand holds its brake (arl.data.format.STANDING_MPS)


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
    if v_des < 0.05 and v < HOLD_MPS:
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


REACTION_SIGMA = 0.5  # shape of the log-normal reaction delay: its std is about half its mean
SPIKE_HALF_S = (0.5, 1.5)  # a steering spike rises for a time drawn from this range, and falls as long


def check_human(options: dict, key: str = "expert") -> dict:
    """The human-like options as floats, or a one-line ConfigError naming ``key.option``."""
    out = {}
    for name, value in options.items():
        if name not in HUMAN_OPTIONS:
            raise ConfigError(f"{key}.{name}: unknown key; keys: {', '.join(HUMAN_OPTIONS)}")
        low, high = HUMAN_OPTIONS[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
            raise ConfigError(f"{key}.{name}: must be a number in {low}..{high}, not {value!r}")
        out[name] = float(value)
    return out


class Expert:
    """Rule-based autopilot: pure pursuit along the route, and a speed that lets it stop
    for red (and stoppable yellow) lights, busy junctions, and vehicles or walkers on
    its path. It returns the contract action, like any other agent.

    A perfect autopilot stands only for a reason and starts the frame it clears, so in its
    data a standing car all but means a stop label, and a model that reads its own speed
    learns that shortcut and never starts (the inertia problem). Five human-like
    behaviours, each off at 0 (so that the benchmark, renderers and benches that do not ask
    for them drive as before), put standing frames with the way clear into the data:

    - ``reaction_s``: when what it stood for ends (a light turns green, a hazard or a
      busy junction clears) it keeps braking for a delay drawn per event from a
      log-normal of this mean (std about half of it): human reaction times are
      right-skewed and never negative, and a normal would need clipping at 0.
    - ``start_delay_s``: each episode starts from rest and waits a delay drawn uniformly
      from 0 to twice this before it moves: how long a parked driver takes to pull out
      has no typical value, and some start at once.
    - ``steer_noise``: the share of its driving time (at ``HOLD_MPS`` or faster) that a
      steering spike is added to the steer it executes, CIL's data collector's
      triangular impulse (rising for 0.5 to 1.5 s to ``steer_noise_peak``, of either sign,
      and falling as long), so that the data holds the car off the lane centre and
      the expert's corrections back. The car moves by the executed action, so that is
      what it returns (and arl-collect records as ``action``: an inverse or forward
      model must see what moved the car); ``intended`` keeps the expert's own action,
      the corrective one that CIL trained on (``labels.expert_action``).
    - ``light_decel``: the deceleration (m/s^2) it brakes at for a light, instead of
      ``decel``: a driver stops firmly at a light that turns, late rather than gently
      from afar, and CARLA's autopilot braked hard once the light was within 10 m. With
      the gentle 2.5 m/s^2 it is down to walking pace before the red-light label comes
      on, so its data has almost no red light seen at speed (8 of 5,645 red frames of a
      test set faster than 4 m/s, stopping up to 4 m short), which is what a learned
      driver meets at 20 km/h.
    - ``stop_short_m``: at a light that it stops for, it aims its front at a point short
      of the line by a distance drawn per light from 0 to this, instead of at the line:
      drivers stop where they stop, and CARLA's autopilot (whose data the paper used)
      stopped at the light's trigger volume, well before the line. A car that stops only
      ever at the line teaches a model that "standing with the head this size, there"
      means red, and a learned driver, which brakes when it sees red and so stands
      earlier, reads red there at a green light too (docs/results/README.md).

    All their randomness is drawn from the generator given to ``reset``, so a seed fixes
    the episode.
    """

    def __init__(self, target_speed: float = TARGET_SPEED, turn_speed: float = 4.5, decel: float = 2.5,
                 wander_m: float = 0.15, wander_tau_s: float = 3.0, dt: float = 0.05, reaction_s: float = 0.0,
                 start_delay_s: float = 0.0, steer_noise: float = 0.0, steer_noise_peak: float = 0.3,
                 stop_short_m: float = 0.0, light_decel: float = 0.0):
        self.target_speed, self.turn_speed, self.decel = target_speed, turn_speed, decel
        # The expert aims at a point that drifts slowly across its lane (an Ornstein-Uhlenbeck
        # offset, std ``wander_m``, at most twice that), as a human or CARLA's autopilot
        # does: a perfectly centred car would have psi = 0 on every straight, leaving
        # nothing to learn there. Small enough that psi on a straight (about
        # atan(offset / 5 m)) stays inside the straight regime (|psi| <= 0.1 rad), so the
        # left and right regimes hold bends and turns only.
        self.wander_m, self.wander_tau_s, self.dt = wander_m, wander_tau_s, dt
        human = check_human({"reaction_s": reaction_s, "start_delay_s": start_delay_s, "steer_noise": steer_noise,
                             "steer_noise_peak": steer_noise_peak, "stop_short_m": stop_short_m,
                             "light_decel": light_decel})
        self.reaction_s, self.start_delay_s = human["reaction_s"], human["start_delay_s"]
        self.steer_noise, self.steer_noise_peak = human["steer_noise"], human["steer_noise_peak"]
        self.stop_short_m, self.light_decel = human["stop_short_m"], human["light_decel"]
        self.short_light, self.short_m = -1, 0.0  # the light last headed for, and how far short of it
        # a spike starts with this chance per frame of driving without one, so that spikes
        # (2 s long on average) fill ``steer_noise`` of the driving time
        mean_spike = float(np.mean(SPIKE_HALF_S)) * 2
        self._spike_p = 1.0 if self.steer_noise >= 1 else dt * self.steer_noise / (mean_spike * (1 - self.steer_noise))
        self.offset, self.rng = 0.0, np.random.default_rng(0)
        self.hold = self.spike_t = self.spike_half = self.spike_sign = 0.0
        self.waiting = False
        self.intended = np.zeros(3, np.float32)

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.offset = float(rng.normal(0.0, self.wander_m)) if self.wander_m > 0 else 0.0
        self.hold = float(rng.uniform(0.0, 2 * self.start_delay_s)) if self.start_delay_s > 0 else 0.0
        self.waiting = False
        self.spike_half = 0.0  # no spike under way
        self.short_light, self.short_m = -1, 0.0

    def _wander(self) -> float:
        if self.wander_m <= 0:
            return 0.0
        a = self.dt / self.wander_tau_s
        self.offset += -a * self.offset + self.wander_m * math.sqrt(2 * a) * float(self.rng.normal())
        return max(-2 * self.wander_m, min(2 * self.wander_m, self.offset))

    def _held(self, v: float, v_des: float) -> bool:
        """Whether it keeps standing for its reaction delay or its start delay: a delay
        starts when what it stood for ends, and ends early if something new needs a stop."""
        if v_des < 0.05 and v < HOLD_MPS:
            self.waiting, self.hold = True, 0.0
        elif self.waiting:
            self.waiting = False
            if self.reaction_s > 0:
                mu = math.log(self.reaction_s) - REACTION_SIGMA ** 2 / 2  # a log-normal of mean reaction_s
                self.hold = float(self.rng.lognormal(mu, REACTION_SIGMA))
        if self.hold <= 0:
            return False
        self.hold -= self.dt
        return True

    def _short_of(self, light: int) -> float:
        """How far short of this light's line it stops, drawn when it first stops for it
        (nothing is drawn with ``stop_short_m`` 0, so the episode is as without it)."""
        if light != self.short_light:
            self.short_light = light
            self.short_m = float(self.rng.uniform(0.0, self.stop_short_m)) if self.stop_short_m > 0 else 0.0
        return self.short_m

    def _spike(self, v: float) -> float:
        """This frame's steering noise: a triangular spike under way, or a new one."""
        if self.spike_half == 0.0:
            if self.steer_noise == 0 or v < HOLD_MPS or self.rng.random() >= self._spike_p:
                return 0.0
            self.spike_t, self.spike_half = 0.0, float(self.rng.uniform(*SPIKE_HALF_S))
            self.spike_sign = 1.0 if self.rng.random() < 0.5 else -1.0
        self.spike_t += self.dt
        if self.spike_t >= 2 * self.spike_half:
            self.spike_half = 0.0
            return 0.0
        return self.spike_sign * self.steer_noise_peak * (1 - abs(self.spike_t / self.spike_half - 1))

    def act(self, w) -> np.ndarray:
        """The action it executes (its steer with the noise added); ``intended`` is its own."""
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
        light_gap = math.inf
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
                light_gap = min(light_gap, d - 0.3 - self._short_of(int(light)))
        v_des = min(v_free, math.sqrt(2 * self.decel * max(0.0, gap)),
                    math.sqrt(2 * (self.light_decel or self.decel) * max(0.0, light_gap)))
        gap = min(gap, light_gap)
        if gap < 0.3:
            v_des = 0.0
        if self._held(v, v_des):
            v_des = 0.0
        throttle, brake = speed_control(v, v_des, v * v / (2 * max(gap, 0.1)) if v > v_des else 0.0)
        self.intended = np.array([steer, throttle, brake], np.float32)
        noise = self._spike(v)
        if noise == 0.0:
            return self.intended.copy()
        return np.array([min(1.0, max(-1.0, steer + noise)), throttle, brake], np.float32)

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
