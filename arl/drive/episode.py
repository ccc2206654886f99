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
from dataclasses import asdict, dataclass

from arl.data.format import STANDING_MPS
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
    from arl.sim.envs import TownEnv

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


def drive(env, agent, route: tuple, weather: str, seed: int, on_frame=None,
          blocked_s: float | None = None) -> tuple[str, dict, int, float]:
    """Run one episode; ``on_frame(obs, info, action)`` sees every frame (videos).
    Returns the outcome, the last info, the number of steps and ``stood_clear_s``."""
    obs, info = env.reset(seed=seed, options={"route": route, "weather": weather})
    agent.reset()
    steps, wait, t = 0, ClearWait(), info["labels"]["time_s"]
    while True:
        action = agent.act(obs, info)
        if on_frame is not None:
            on_frame(obs, info, action)
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        labels = info["labels"]
        waited = wait.step(labels, labels["time_s"] - t)
        t = labels["time_s"]
        if terminated or truncated:
            return outcome_of(labels, truncated and not terminated), info, steps, wait.longest
        if blocked_s is not None and waited >= blocked_s:
            return "blocked", info, steps, wait.longest


def run_episode(env, agent, town: str, traffic: str, index: int, route: tuple, weather: str, seed: int,
                repetition: int, on_frame=None, blocked_s: float | None = None) -> Episode:
    """``blocked_s``: end the episode as "blocked" after this long a clear wait (module docstring)."""
    t0, c0 = time.perf_counter(), time.process_time()
    outcome, info, steps, stood = drive(env, agent, route, weather, seed, on_frame, blocked_s)
    inf, labels = info["infractions"], info["labels"]
    c = inf["collisions"]
    return Episode(town, traffic, index, weather, seed, repetition, outcome, c["vehicle"], c["pedestrian"],
                   c["static"], inf["red_lights_crossed"], inf["lights_passed"], round(env.world.route.length, 1),
                   round(100 * labels["route_progress"], 2), round(labels["time_s"], 2), steps, round(stood, 2),
                   round(time.perf_counter() - t0, 3), round(time.process_time() - c0, 3))
