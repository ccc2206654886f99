"""The NoCrash-style benchmark: fixed routes x repetitions, episodes in worker processes.

Episode seeds come from (seed, route, repetition) alone, so results do not depend on the
number of workers or the order episodes finish in. The weather does not enter the seed:
it changes only what cameras see, so the train and new weather sets face the same
traffic, and an agent that ignores the cameras scores the same under both. As in
NoCrash, every route is driven under every weather of the set (25 routes x 4 training
weathers, 25 x 2 new ones); ``weathers_per_route="one"`` cycles the weathers over the
routes instead (route i, repetition r gets weather (i + r) mod the set's size), for
quick checks. So an episode of an agent without cameras (the ground-truth driver) is
driven once and copied to every weather that asks for it (the copies' ``wall_s`` and
``cpu_s`` are 0): the whole ground-truth benchmark costs one weather's episodes.
"""

from __future__ import annotations

import multiprocessing as mp
from dataclasses import dataclass, field, replace

import numpy as np

from arl.config import ConfigError
from arl.drive.episode import Episode, make_env, run_episode
from arl.drive.routes import route_spec
from arl.sim.envs import WEATHER_SETS
from arl.sim.labels import LOOKAHEAD_M
from arl.sim.scene import WEATHERS
from arl.sim.world import check_lookahead

TRAFFIC = ("empty", "regular", "dense")
WEATHERS_PER_ROUTE = ("all", "one")


@dataclass
class Task:
    """What to drive: one town, traffic and weather set; the agent as a config dict."""

    agent: dict
    town: str = "town01"
    traffic: str = "dense"
    weather: str = "train"
    routes: list[int] = field(default_factory=lambda: list(range(25)))
    repetitions: int = 1
    seed: int = 0
    video_dir: str | None = None
    max_route_m: float | None = None  # cut routes short (tests, training checks)
    max_steps: int | None = None  # and episodes (a cut episode is a timeout)
    weathers_per_route: str = "all"  # NoCrash's; "one" cycles the weathers over the routes
    lookahead_m: float = LOOKAHEAD_M  # how far ahead the route point of psi lies

    def weathers(self) -> tuple[str, ...]:
        if self.weather in WEATHER_SETS:
            return WEATHER_SETS[self.weather]
        if self.weather in WEATHERS:
            return (self.weather,)
        raise ConfigError(f"weather: '{self.weather}' is not train, new or one of {', '.join(WEATHERS)}")

    def episodes(self) -> list[tuple[int, int, str, int]]:
        """(route, repetition, weather, seed) of every episode."""
        ws = self.weathers()
        if self.weathers_per_route == "one":
            return [(r, k, ws[(r + k) % len(ws)], episode_seed(self.seed, r, k))
                    for k in range(self.repetitions) for r in self.routes]
        return [(r, k, w, episode_seed(self.seed, r, k)) for k in range(self.repetitions) for r in self.routes
                for w in ws]


def episode_seed(seed: int, route: int, repetition: int) -> int:
    return int(np.random.SeedSequence([seed, route, repetition]).generate_state(1)[0] % 2**31)


def check_town(town: str) -> None:
    from arl.registry import PluginError, registry

    try:
        registry("towns").get(town)
    except PluginError:
        raise ConfigError(f"town: '{town}' does not exist; towns: {', '.join(registry('towns').names())}") from None


# ---- one worker process: envs and agents are built once and kept

_ENVS: dict = {}
_AGENTS: dict = {}


def _agent(task: Task):
    from arl.drive.agent import build_agent

    key = repr(task.agent)
    if key not in _AGENTS:
        _AGENTS[key] = build_agent(task.agent)
    return _AGENTS[key]


def _worker_state(task: Task):
    agent = _agent(task)
    sensors = list(agent.sensors)
    if task.video_dir is not None:
        sensors += [s for s in ("central", "bev") if s not in sensors]
    ekey = (task.town, task.traffic, tuple(sensors), task.max_steps, task.lookahead_m)
    if ekey not in _ENVS:
        _ENVS[ekey] = make_env(task.town, task.traffic, sensors, task.max_steps, task.lookahead_m)
    return _ENVS[ekey], agent


def drive_one(job: tuple[Task, tuple]) -> Episode:
    task, (route, repetition, weather, seed) = job
    env, agent = _worker_state(task)
    recorder = None
    if task.video_dir is not None:
        from arl.drive.video import Recorder

        recorder = Recorder(agent)
    ep = run_episode(env, agent, task.town, task.traffic, route, route_spec(task.town, route, task.max_route_m),
                     weather, seed, repetition, recorder)
    if recorder is not None:
        recorder.save(f"{task.video_dir}/{task.town}_{task.traffic}_{weather}_r{route:02d}_k{repetition}_{ep.outcome}")
    return ep


def _one_thread() -> None:
    import os

    os.environ["OMP_NUM_THREADS"] = "1"  # one core per worker (torch reads it on import)


def check_task(task: Task) -> None:
    check_town(task.town)
    if task.traffic not in TRAFFIC:
        raise ConfigError(f"traffic: '{task.traffic}' is not one of {', '.join(TRAFFIC)}")
    if task.repetitions < 1:
        raise ConfigError(f"repetitions: must be at least 1, not {task.repetitions}")
    if task.weathers_per_route not in WEATHERS_PER_ROUTE:
        raise ConfigError(f"weathers_per_route: '{task.weathers_per_route}' is not one of "
                          f"{', '.join(WEATHERS_PER_ROUTE)}")
    check_lookahead(task.lookahead_m)
    task.weathers()


def run_tasks(tasks: list[Task], workers: int = 1, progress: bool = False) -> list[list[Episode]]:
    """The episodes of each task (sorted by repetition, route), all run in one pool.

    Dense traffic goes first: its episodes are the slowest, and starting them early keeps
    every worker busy until the end."""
    from tqdm import tqdm

    if workers < 1:
        raise ConfigError(f"workers: must be at least 1, not {workers}")
    for task in tasks:
        check_task(task)
        _agent(task)  # a bad agent config or checkpoint fails here, once
    cost = {"dense": 0, "regular": 1, "empty": 2}
    jobs, copies, seen = [], [], set()  # a weather-blind episode is driven once, then copied
    for i, t in enumerate(tasks):
        for e in t.episodes():
            key = _blind_key(t, e)
            if key in seen:
                copies.append((i, e[2], key))
                continue
            if key is not None:
                seen.add(key)
            jobs.append((i, (t, e), key))
    jobs.sort(key=lambda j: cost[j[1][0].traffic])
    bar = tqdm(total=len(jobs), unit="episode", desc="drive", disable=not progress, smoothing=0.05)
    results: list[list[Episode]] = [[] for _ in tasks]
    driven: dict[tuple, Episode] = {}

    def done(k: int, ep: Episode) -> None:
        i, _, key = jobs[k]
        results[i].append(ep)
        if key is not None:
            driven[key] = ep
        bar.update()

    try:
        if workers == 1:
            for k, (_, job, _) in enumerate(jobs):
                done(k, drive_one(job))
        else:
            with mp.get_context("spawn").Pool(min(workers, len(jobs)), initializer=_one_thread) as pool:
                for k, ep in pool.imap_unordered(_indexed, [(k, job) for k, (_, job, _) in enumerate(jobs)]):
                    done(k, ep)
    finally:
        bar.close()
    for i, weather, key in copies:
        results[i].append(replace(driven[key], weather=weather, wall_s=0.0, cpu_s=0.0))
    return [sorted(r, key=lambda e: (e.repetition, e.route, t.weathers().index(e.weather)))
            for r, t in zip(results, tasks)]


def _blind_key(task: Task, episode: tuple) -> tuple | None:
    """What an episode's outcome depends on when the agent has no camera: all but the weather."""
    if task.video_dir is not None or list(_agent(task).sensors):
        return None
    route, repetition, _, seed = episode
    return (repr(task.agent), task.town, task.traffic, task.max_route_m, task.max_steps, task.lookahead_m, route,
            repetition, seed)


def _indexed(job: tuple[int, tuple]) -> tuple[int, Episode]:
    return job[0], drive_one(job[1])
