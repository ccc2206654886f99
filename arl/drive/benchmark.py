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

``batch`` cars of a camera agent drive in lockstep in each worker, each slot with its own
env and per-episode agent state, the model run once per frame on all of their pictures
(arl.drive.agent.answer_all): a slot whose episode ends takes the next of its worker's
queue. The forward pass gives each frame the bits it gets alone (arl.drive.batch.BatchOfOnes),
so the episodes are those of ``batch=1``, frame for frame; only ``wall_s`` and ``cpu_s``
differ, an episode charged its share of each forward pass its frame was in.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from dataclasses import dataclass, field, replace

import numpy as np
from tqdm import tqdm

from arl.config import ConfigError
from arl.drive.episode import Episode, EpisodeRun, charged, make_env
from arl.drive.routes import route_spec
from arl.registry import registry
from arl.sim.labels import LOOKAHEAD_M
from arl.sim.scene import weather_set
from arl.sim.sensor import check_sensor_params
from arl.sim.world import check_lookahead, resolve_town
from arl.words import WEATHERS_PER_ROUTE

QUEUE_PER_SLOT = 2  # episodes per slot in one worker's job: a slot whose car crashes early drives on


@dataclass
class Condition:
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
    sensor_params: dict = field(default_factory=dict)  # sensor name -> its parameters (arl.sim.sensor)
    blocked_s: float | None = None  # end an episode after this long a clear wait (arl.drive.episode)

    def weathers(self) -> tuple[str, ...]:
        return weather_set(self.weather)

    def episodes(self) -> list[tuple[int, int, str, int]]:
        """(route, repetition, weather, seed) of every episode."""
        ws = self.weathers()
        if self.weathers_per_route == "one":
            return [(r, k, ws[(r + k) % len(ws)], episode_seed(self.seed, r, k))
                    for k in range(self.repetitions) for r in self.routes]
        return [(r, k, w, episode_seed(self.seed, r, k)) for k in range(self.repetitions) for r in self.routes
                for w in ws]


#: one worker's queue: its job indices, the condition, the episodes, the cars in lockstep
Chunk = tuple[list[int], Condition, list[tuple], int]


def episode_seed(seed: int, route: int, repetition: int) -> int:
    return int(np.random.SeedSequence([seed, route, repetition]).generate_state(1)[0] % 2**31)


def check_town(town: str) -> None:
    if town not in registry("towns"):
        raise ConfigError(f"town: '{town}' does not exist; towns: {', '.join(registry('towns').names())}")


def traffic_presets(town: str) -> dict[str, tuple[int, int]]:
    """The town's traffic presets (its spec's), which the benchmark drives by name."""
    return resolve_town(town).presets()


# ---- what one process keeps between episodes

class WorkerState:
    """The envs and agents of one process, each built once and kept for the run: a pool
    process gets its own from the pool's initializer, a one-process run makes one, and
    both are gone when the run ends."""

    def __init__(self):
        self.envs: dict = {}
        self.agents: dict = {}

    def agent(self, condition: Condition, slot: int = 0):
        """The condition's agent; ``slot`` k > 0: another car on the same model (``Agent.slot()``)."""
        from arl.drive.agent import build_agent  # lazy: torch, only once an agent drives

        key = (repr(condition.agent), slot)
        if key not in self.agents:
            self.agents[key] = self.agent(condition).slot() if slot else build_agent(condition.agent)
        return self.agents[key]

    def slots(self, condition: Condition, batch: int) -> int:
        """How many cars of the condition drive in lockstep: one for an agent without a
        camera (no forward pass to share) or without ``answers``."""
        agent = self.agent(condition)
        return batch if agent.sensors and hasattr(agent, "answers") and hasattr(agent, "slot") else 1

    def env_and_agent(self, condition: Condition, slot: int = 0):
        agent = self.agent(condition, slot)
        sensors = list(agent.sensors)
        if condition.video_dir is not None:
            from arl.drive.video import SENSORS  # lazy: PIL, only with video=true

            sensors += [s for s in SENSORS if s not in sensors]
        key = (condition.town, condition.traffic, tuple(sensors), condition.max_steps, condition.lookahead_m,
               repr(condition.sensor_params), slot)
        if key not in self.envs:
            self.envs[key] = make_env(condition.town, condition.traffic, sensors, condition.max_steps,
                                      condition.lookahead_m, condition.sensor_params)
        return self.envs[key], agent

    def drive(self, condition: Condition, episode: tuple) -> Episode:
        (ep,) = self.drive_many(condition, [episode])
        return ep

    def drive_many(self, condition: Condition, episodes: list[tuple], batch: int = 1) -> list[Episode]:
        """The episodes in order, driven ``slots(condition, batch)`` cars at a time in lockstep."""
        from arl.drive.agent import answer_all  # lazy: torch, as build_agent

        c = condition
        n = min(self.slots(c, batch), len(episodes))
        queue = list(enumerate(episodes))[::-1]
        driven: list[Episode | None] = [None] * len(episodes)
        running: dict[int, tuple] = {}  # slot -> (episode's index, its EpisodeRun, its video Recorder)
        while queue or running:
            for k in range(n):
                if k not in running and queue:
                    running[k] = self._start(c, k, *queue.pop())
            todo = [run for _, run, _ in running.values() if n > 1 and not run.agent.answer.holds(run.obs)]
            if todo:
                with charged(todo):
                    answer_all([run.agent for run in todo], [run.obs for run in todo])
            for k, (j, run, recorder) in list(running.items()):
                if run.step() is not None:
                    driven[j] = self._end(c, episodes[j], run, recorder)
                    del running[k]
        return driven

    def _start(self, condition: Condition, slot: int, j: int, episode: tuple) -> tuple:
        route, _, weather, seed = episode
        c = condition
        env, agent = self.env_and_agent(c, slot)
        recorder = None
        if c.video_dir is not None:
            from arl.drive.video import Recorder  # lazy: PIL, only with video=true

            recorder = Recorder(agent)
        return j, EpisodeRun(env, agent, route_spec(c.town, route, c.max_route_m), weather, seed, recorder,
                             c.blocked_s), recorder

    @staticmethod
    def _end(condition: Condition, episode: tuple, run: EpisodeRun, recorder) -> Episode:
        route, repetition, weather, seed = episode
        c = condition
        ep = run.episode(c.town, c.traffic, route, weather, seed, repetition)
        if recorder is not None:
            recorder.save(f"{c.video_dir}/{c.town}_{c.traffic}_{weather}_r{route:02d}_k{repetition}_{ep.outcome}")
        return ep


_POOL_STATE: WorkerState | None = None  # set in each pool process by _init_pool_process


def _init_pool_process() -> None:
    global _POOL_STATE
    os.environ["OMP_NUM_THREADS"] = "1"  # one core per worker (torch reads it on import)
    _POOL_STATE = WorkerState()


def _drive_in_pool(job: tuple[list[int], Condition, list[tuple], int]) -> tuple[list[int], list[Episode]]:
    ks, condition, episodes, batch = job
    return ks, _POOL_STATE.drive_many(condition, episodes, batch)


def check_condition(condition: Condition) -> None:
    check_town(condition.town)
    presets = traffic_presets(condition.town)
    if condition.traffic not in presets:
        raise ConfigError(f"traffic: town {condition.town} has no traffic '{condition.traffic}'; "
                          f"its presets: {', '.join(presets)}")
    if condition.repetitions < 1:
        raise ConfigError(f"repetitions: must be at least 1, not {condition.repetitions}")
    if condition.weathers_per_route not in WEATHERS_PER_ROUTE:
        raise ConfigError(f"weathers_per_route: '{condition.weathers_per_route}' is not one of "
                          f"{', '.join(WEATHERS_PER_ROUTE)}")
    check_lookahead(condition.lookahead_m)
    if condition.blocked_s is not None and not condition.blocked_s > 0:
        raise ConfigError(f"blocked_s: must be above 0 (or null: never), not {condition.blocked_s}")
    check_sensor_params(condition.sensor_params)
    condition.weathers()


def run_conditions(conditions: list[Condition], workers: int = 1, progress: bool = False,
                   batch: int = 1) -> list[list[Episode]]:
    """The episodes of each condition (sorted by repetition, route), all run in one pool,
    ``batch`` cars of a camera agent in lockstep per worker (module docstring).

    The busiest traffic goes first (most vehicles and walkers): its episodes are the
    slowest, and starting them early keeps every worker busy until the end."""
    if workers < 1:
        raise ConfigError(f"workers: must be at least 1, not {workers}")
    if batch < 1:
        raise ConfigError(f"batch: must be at least 1, not {batch}")
    state = WorkerState()
    for condition in conditions:
        check_condition(condition)
        state.agent(condition)  # a bad agent config or checkpoint fails here, once
    crowd = {(t.town, t.traffic): sum(traffic_presets(t.town)[t.traffic]) for t in conditions}
    jobs, copies, seen = [], [], set()  # a weather-blind episode is driven once, then copied
    for i, t in enumerate(conditions):
        for e in t.episodes():
            key = _blind_key(t, e, state)
            if key in seen:
                copies.append((i, e[2], key))
                continue
            if key is not None:
                seen.add(key)
            jobs.append((i, (t, e), key))
    jobs.sort(key=lambda j: -crowd[j[1][0].town, j[1][0].traffic])
    chunks = _chunks(jobs, [state.slots(t, batch) for t in conditions], workers)
    bar = tqdm(total=len(jobs), unit="episode", desc="drive", disable=not progress, smoothing=0.05)
    results: list[list[Episode]] = [[] for _ in conditions]
    driven: dict[tuple, Episode] = {}

    def done(ks: list[int], eps: list[Episode]) -> None:
        for k, ep in zip(ks, eps):
            i, _, key = jobs[k]
            results[i].append(ep)
            if key is not None:
                driven[key] = ep
        bar.update(len(ks))

    try:
        if workers == 1:
            for chunk in chunks:
                done(chunk[0], state.drive_many(*chunk[1:]))
        else:
            with mp.get_context("spawn").Pool(min(workers, len(chunks)), initializer=_init_pool_process) as pool:
                for ks, eps in pool.imap_unordered(_drive_in_pool, chunks):
                    done(ks, eps)
    finally:
        bar.close()
    for i, weather, key in copies:
        results[i].append(replace(driven[key], weather=weather, wall_s=0.0, cpu_s=0.0))
    return [sorted(r, key=lambda e: (e.repetition, e.route, c.weathers().index(e.weather)))
            for r, c in zip(results, conditions)]


def _chunks(jobs: list[tuple], slots: list[int], workers: int = 1) -> list[Chunk]:
    """The jobs as worker queues (job indices, condition, episodes, slots): one episode
    each where condition i drives one car at a time (``slots[i]``), else its episodes cut
    into a multiple of ``workers`` runs of at most ``QUEUE_PER_SLOT`` per slot, as equal as
    can be: 25 episodes on 2 workers as 13 and 12, not 16 and 9, which would keep one
    worker driving while the other waits."""
    count = [0] * len(slots)
    for i, _, _ in jobs:
        count[i] += 1
    size = []
    for n, s in zip(count, slots):
        runs = workers * -(-n // (workers * s * QUEUE_PER_SLOT))
        size.append(-(-n // runs) if s > 1 else 1)
    chunks: list[Chunk] = []
    for k, (i, (t, e), _) in enumerate(jobs):
        if chunks and chunks[-1][1] is t and len(chunks[-1][0]) < size[i]:
            chunks[-1][0].append(k)
            chunks[-1][2].append(e)
        else:
            chunks.append(([k], t, [e], slots[i]))
    return chunks


def _blind_key(condition: Condition, episode: tuple, state: WorkerState) -> tuple | None:
    """What an episode's outcome depends on when the agent has no camera: all but the weather."""
    c = condition
    if c.video_dir is not None or list(state.agent(c).sensors):
        return None
    route, repetition, _, seed = episode
    return (repr(c.agent), c.town, c.traffic, c.max_route_m, c.max_steps, c.lookahead_m, c.blocked_s, route,
            repetition, seed)
