"""``arl bench drive``: closed-loop driving throughput.

Three figures: frames/s of a model-driven car (camera rendering plus one forward pass per
frame, one core, untrained BC networks of each encoder); frames/s of a car standing in the
empty town, where the picture repeats and the agent keeps its last answer
(arl.drive.agent.LastAnswer), against the same frames with every answer computed; and the
wall time of the whole ground-truth benchmark (2 towns x 3 traffic levels x 25 routes x 2
weather sets = 300 episodes), which renders nothing and runs in ``workers`` processes.
"""

from __future__ import annotations

import statistics
import time


def build_encoder(name: str):
    """An encoder by its config name (``conf/encoder/NAME.yaml``, as arl-train's
    ``encoder=NAME``: ``tiny_grid`` is ``tiny`` with a grid), else by its plugin name."""
    from pathlib import Path

    from omegaconf import OmegaConf

    from arl.config import build_plugin, conf_dir

    path = Path(conf_dir()) / "encoder" / f"{name}.yaml"
    return build_plugin("encoders", OmegaConf.to_container(OmegaConf.load(path)) if path.is_file() else {"name": name})


def untrained_bc_agent(encoder: str):
    """The end-to-end agent on an untrained BC network, on one core: what the figures time."""
    import torch

    from arl.config import build_plugin
    from arl.drive.policy import PolicyAgent

    torch.set_num_threads(1)
    return PolicyAgent(build_plugin("objectives", {"name": "bc"}, build_encoder(encoder)).eval())


def model_frames_per_s(encoder: str, frames: int, seed: int = 0) -> float:
    from arl.drive.episode import make_env
    from arl.drive.routes import route_spec

    agent = untrained_bc_agent(encoder)
    env = make_env("town01", "regular", agent.sensors)
    obs, info = env.reset(seed=seed, options={"route": route_spec("town01", 0)})
    t0 = time.perf_counter()
    for _ in range(frames):
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        if terminated or truncated:
            obs, info = env.reset(seed=seed, options={"route": route_spec("town01", 0)})
    return frames / (time.perf_counter() - t0)


def standing_frames_per_s(encoder: str, frames: int, keep: bool) -> float:
    """A learned car that stands with the way clear is most of a driving table's frames:
    here the car is held still in the empty town while the agent answers every frame."""
    import numpy as np

    from arl.drive.episode import make_env
    from arl.drive.routes import route_spec

    agent = untrained_bc_agent(encoder)
    if not keep:
        agent.answer.get = lambda obs, answer: answer()
    env = make_env("town01", "empty", agent.sensors)
    # a dry weather: drawn rain changes every picture, and nothing would repeat
    obs, info = env.reset(seed=0, options={"route": route_spec("town01", 0), "weather": "clear_noon"})
    brake = np.array([0.0, 0.0, 1.0], np.float32)
    t0 = time.perf_counter()
    for _ in range(frames):
        agent.act(obs, info)
        obs, _, _, _, info = env.step(brake)
    return frames / (time.perf_counter() - t0)


def full_benchmark_s(workers: int = 2, routes: int = 25) -> dict:
    from omegaconf import OmegaConf

    from arl.config import conf_dir
    from arl.drive.benchmark import Condition, run_conditions
    from arl.sim.scene import TRAFFIC

    agent = OmegaConf.load(f"{conf_dir()}/agent/affordances.yaml")
    agent.affordances, agent.model_ckpt = "ground_truth", None
    agent = OmegaConf.to_container(agent, resolve=True)
    conditions = [Condition(agent=agent, town=town, traffic=traffic, weather=weather, routes=list(range(routes)))
                  for town in ("town01", "town02") for traffic in TRAFFIC for weather in ("train", "new")]
    t0 = time.perf_counter()
    episodes = run_conditions(conditions, workers)
    flat = [e for eps in episodes for e in eps]
    # cpu_s / workers: the wall time the same run takes on that many idle cores
    return {"seconds": time.perf_counter() - t0, "episodes": len(flat), "steps": sum(e.steps for e in flat),
            "cpu_s": sum(e.cpu_s for e in flat), "cpu_s_per_worker": sum(e.cpu_s for e in flat) / workers}


def run(encoders=("tiny", "resnet34"), frames: int = 200, repeats: int = 3, workers: int = 2, full: bool = True):
    for encoder in encoders:
        rates = [model_frames_per_s(encoder, frames, seed=r) for r in range(repeats)]
        yield {"name": "drive_model", "encoder": encoder, "frames_per_s": statistics.median(rates),
               "min": min(rates), "max": max(rates), "repeats": repeats, "frames": frames}
        rates = {keep: [] for keep in (True, False)}
        for _ in range(repeats):  # alternated, so that a drift of the host's speed falls on both
            for keep in rates:
                rates[keep].append(standing_frames_per_s(encoder, frames, keep))
        kept, computed = (statistics.median(rates[k]) for k in (True, False))
        yield {"name": "drive_standing", "encoder": encoder, "frames_per_s": kept, "computed_frames_per_s": computed,
               "speedup": kept / computed, "repeats": repeats, "frames": frames}
    if full:
        res = full_benchmark_s(workers)
        yield {"name": "drive_ground_truth_benchmark", "workers": workers, **res,
               "steps_per_s": res["steps"] / res["seconds"]}
