"""Driving one episode slot of arl-collect: the simulator episodes that fill it, as frames.

Every episode is seeded from (seed, slot, restart) alone, so what a slot holds does not
depend on which process drove it or what it drove before.
"""

from __future__ import annotations

import numpy as np
import simplejpeg

from arl.collect.spec import CollectSpec
from arl.data.format import meta_labels
from arl.sim.envs import TownEnv


def episode_seed(seed: int, episode: int, restart: int = 0) -> int:
    key = [seed, episode] if restart == 0 else [seed, episode, restart]
    return int(np.random.SeedSequence(key).generate_state(1)[0])


#: an episode slot that ends early (a crash, the goal) is refilled by new simulator
#: episodes, numbered slot * RESTARTS + j, until it holds frames_per_episode frames: the
#: random policy crashes often, and its data set must be as long as the expert's
RESTARTS = 1000


class Worker:
    """What one collecting process keeps: its simulator env (rebuilt only when a spec
    needs another town, traffic or cameras) and the frame counter it shares with the
    run's progress bar. A pool process gets its own from the pool's initializer; a
    one-process run makes one; both end with the run."""

    def __init__(self, counter=None):
        self.counter = counter
        self._env = None
        self._env_key = None

    def env(self, spec: CollectSpec):
        key = (spec.town, spec.traffic, spec.cameras, repr(spec.sensor_params), spec.route_min_m, spec.jaywalk_rate,
               spec.lookahead_m, repr(spec.expert))
        if self._env is None or self._env_key != key:
            self._env = TownEnv(town=spec.town, traffic=spec.traffic, sensors=list(spec.cameras),
                                sensor_params=spec.sensor_params, weather=list(spec.weathers),
                                route_min_m=spec.route_min_m,
                                jaywalk_rate=spec.jaywalk_rate, lookahead_m=spec.lookahead_m,
                                expert=spec.expert)
            self._env_key = key
        return self._env

    def count_frame(self) -> None:
        if self.counter is not None:
            with self.counter.get_lock():
                self.counter.value += 1


def _action(action) -> dict:
    steer, throttle, brake = (round(float(x), 5) for x in np.clip(action, [-1, 0, 0], [1, 1, 1]))
    return {"steer": steer, "throttle": throttle, "brake": brake}


def drive_slot(worker: Worker, spec: CollectSpec, slot: int) -> list[list[dict]]:
    """The simulator episodes that fill one episode slot, in order."""
    episodes, total = [], 0
    for j in range(RESTARTS):
        frames = drive_episode(worker, spec, slot, j, spec.frames_per_episode - total)
        episodes.append(frames)
        total += len(frames)
        if total >= spec.frames_per_episode:
            break
    return episodes


def drive_episode(worker: Worker, spec: CollectSpec, slot: int, restart: int, max_frames: int) -> list[dict]:
    """The frames of one episode: o_t, the policy's a_t (its reaction to o_t), labels of o_t.

    ``action`` is what the car executed; the expert's frames also keep its own action as
    ``labels.expert_action``, which differs only while steering noise is injected
    (arl.sim.ego.Expert: the corrective action that CIL trained on)."""
    env = worker.env(spec)
    episode = slot * RESTARTS + restart
    weather = spec.weather_of(slot)
    obs, info = env.reset(seed=episode_seed(spec.seed, slot, restart), options={"weather": weather})
    frames = []
    for f in range(max_frames):
        action = env.expert_action() if spec.policy == "expert" else env.random_action()
        labels = info["labels"]
        meta = {"episode": episode, "frame": f, "time_s": round(f * env.world.dt, 4), "town": spec.town,
                "weather": weather, "traffic": spec.traffic, "policy": spec.policy,
                "speed": round(labels["speed"], 4), "command": labels["command"],
                "action": _action(action),
                "affordances": {k: (round(float(v), 6) if k == "relative_angle" else int(v))
                                for k, v in info["affordances"].items()},
                "collision": bool(labels["collision"]), "labels": meta_labels(labels)}
        if spec.policy == "expert":
            meta["labels"]["expert_action"] = _action(env.world.expert.intended)
        jpegs = {cam: simplejpeg.encode_jpeg(np.ascontiguousarray(obs[cam]), quality=spec.jpeg_quality,
                                             colorspace="RGB") for cam in spec.cameras}
        frames.append({"jpegs": jpegs, "meta": meta})
        worker.count_frame()
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    return frames
