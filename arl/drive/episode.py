"""One benchmark episode: an agent drives one fixed route until it succeeds or fails.

An episode fails on the first collision, on being more than 30 m off its route, or on
running out of time (0.8 s per metre of route); it succeeds when the goal is reached.
Red lights crossed are counted, not fatal. Everything about an episode follows from
(town, traffic, route, weather, seed), so workers can run episodes in any order.

A car that stands where nothing asks it to (no walker or vehicle within ``RANGE_M``
ahead, no red or yellow light) spends the rest of its time limit standing unless its
own prediction changes, and such episodes are most of a learned model's driving time:
``stood_clear_s`` records the longest such wait of each episode (the clear-standing
time summed since the car last moved: a car that stands through several light cycles
adds up its green phases), and ``blocked_s`` ends the episode once the wait reaches it,
as "blocked" (the CARLA leaderboard's agent-blocked end, with the ground truth's reasons
to stand taken out of the clock). Off by default, as in NoCrash: learned cars have stood
minutes with the way clear and then arrived, so a threshold short enough to save time
ends successes (docs/results/README.md, "The driving tables' time").
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass

from arl.data.format import STANDING_MPS
from arl.sim.envs import TownEnv
from arl.sim.labels import LOOKAHEAD_M

OUTCOMES = ("success", "collision_vehicle", "collision_pedestrian", "collision_static", "timeout", "off_route",
            "blocked")
OFF_ROUTE_M = 30.0
TIMEOUT_S_PER_M = 0.8


@dataclass
class Episode:
    """One row of episodes.csv."""

    town: str
    traffic: str
    route: int
    weather: str
    seed: int
    repetition: int
    outcome: str
    collisions_vehicle: int
    collisions_pedestrian: int
    collisions_static: int
    red_lights_crossed: int
    lights_passed: int
    route_length_m: float
    completion: float  # % of the route driven
    time_s: float
    steps: int
    stood_clear_s: float  # the longest wait with the way clear (module docstring)
    wall_s: float
    cpu_s: float  # this process's CPU time: the cost on an idle core, whatever else runs

    def row(self) -> dict:
        return asdict(self)


def make_env(town: str, traffic: str, sensors=(), max_steps: int | None = None, lookahead_m: float = LOOKAHEAD_M,
             sensor_params: dict | None = None):
    """``max_steps`` cuts episodes short (counted as timeouts): quick checks only;
    ``lookahead_m``: how far ahead lies the route point that psi aims at;
    ``sensor_params``: sensor name -> the parameters it is built with."""
    return TownEnv(town=town, traffic=traffic, sensors=list(sensors), sensor_params=sensor_params,
                   terminate_on_collision=True, timeout_s_per_m=TIMEOUT_S_PER_M, max_route_distance_m=OFF_ROUTE_M,
                   max_steps=max_steps, lookahead_m=lookahead_m)


def outcome_of(labels: dict, truncated: bool) -> str:
    if labels["collision"]:
        return f"collision_{labels['collision_kinds'][0]}"
    if labels["distance_from_route"] > OFF_ROUTE_M:
        return "off_route"
    if labels["route_completed"]:
        return "success"
    assert truncated, "an episode ended without a reason"
    return "timeout"


def way_clear(labels: dict) -> bool:
    """Nothing the ground truth sees asks the car to stand: no walker or vehicle within
    ``RANGE_M`` ahead (their distance labels are null), no red or yellow light."""
    return (labels["pedestrian_distance"] is None and labels["vehicle_distance"] is None
            and labels["light_state"] in ("none", "green"))


class ClearWait:
    """The clear-standing time since the car last moved (module docstring), and its longest."""

    def __init__(self):
        self.now = self.longest = 0.0

    def step(self, labels: dict, dt: float) -> float:
        if labels["speed"] >= STANDING_MPS:
            self.now = 0.0
        elif way_clear(labels):
            self.now += dt
            self.longest = max(self.longest, self.now)
        return self.now


class EpisodeRun:
    """One episode under way, a frame per ``step()``: what the one-at-a-time drive and the
    benchmark's lockstep of several cars (arl.drive.benchmark) both advance, so that an
    episode is the same whichever drives it. It keeps its own ``wall_s`` and ``cpu_s``:
    its reset and steps, plus what the lockstep ``charge``s it of a shared forward pass."""

    def __init__(self, env, agent, route: tuple, weather: str, seed: int, on_frame=None,
                 blocked_s: float | None = None):
        self.env, self.agent, self.on_frame, self.blocked_s = env, agent, on_frame, blocked_s
        self.wall_s = self.cpu_s = 0.0
        with self.timed():
            self.obs, self.info = env.reset(seed=seed, options={"route": route, "weather": weather})
            agent.reset()
        self.steps, self.wait, self.t = 0, ClearWait(), self.info["labels"]["time_s"]
        self.outcome: str | None = None

    def timed(self):
        return charged([self])

    def charge(self, wall_s: float, cpu_s: float) -> None:
        self.wall_s += wall_s
        self.cpu_s += cpu_s

    def step(self) -> str | None:
        """One frame; the outcome once the episode has ended (then ``info`` is its last)."""
        with self.timed():
            action = self.agent.act(self.obs, self.info)
            if self.on_frame is not None:
                self.on_frame(self.obs, self.info, action)
            self.obs, _, terminated, truncated, self.info = self.env.step(action)
            self.steps += 1
            labels = self.info["labels"]
            waited = self.wait.step(labels, labels["time_s"] - self.t)
            self.t = labels["time_s"]
            if terminated or truncated:
                self.outcome = outcome_of(labels, truncated and not terminated)
            elif self.blocked_s is not None and waited >= self.blocked_s:
                self.outcome = "blocked"
        return self.outcome

    def finish(self) -> "EpisodeRun":
        """Step to the end, one car alone."""
        while self.step() is None:
            pass
        return self

    def episode(self, town: str, traffic: str, index: int, weather: str, seed: int, repetition: int) -> Episode:
        """The row of the ended episode."""
        inf, labels = self.info["infractions"], self.info["labels"]
        c = inf["collisions"]
        return Episode(town, traffic, index, weather, seed, repetition, self.outcome, c["vehicle"], c["pedestrian"],
                       c["static"], inf["red_lights_crossed"], inf["lights_passed"],
                       round(self.env.world.route.length, 1), round(100 * labels["route_progress"], 2),
                       round(labels["time_s"], 2), self.steps, round(self.wait.longest, 2), round(self.wall_s, 3),
                       round(self.cpu_s, 3))


@contextmanager
def charged(runs: list[EpisodeRun]):
    """Time the block, and charge each of ``runs`` an equal share of it."""
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        yield
    finally:
        wall_s, cpu_s = time.perf_counter() - t0, time.process_time() - c0
        for run in runs:
            run.charge(wall_s / len(runs), cpu_s / len(runs))


def drive(env, agent, route: tuple, weather: str, seed: int, on_frame=None,
          blocked_s: float | None = None) -> tuple[str, dict, int, float]:
    """Run one episode; ``on_frame(obs, info, action)`` sees every frame (videos).
    Returns the outcome, the last info, the number of steps and ``stood_clear_s``."""
    run = EpisodeRun(env, agent, route, weather, seed, on_frame, blocked_s).finish()
    return run.outcome, run.info, run.steps, run.wait.longest


def run_episode(env, agent, town: str, traffic: str, index: int, route: tuple, weather: str, seed: int,
                repetition: int, on_frame=None, blocked_s: float | None = None) -> Episode:
    """``blocked_s``: end the episode as "blocked" after this long a clear wait (module docstring)."""
    run = EpisodeRun(env, agent, route, weather, seed, on_frame, blocked_s).finish()
    return run.episode(town, traffic, index, weather, seed, repetition)
