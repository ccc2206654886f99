"""``arl bench drive``: closed-loop driving throughput.

Four figures: frames/s of a model-driven car (camera rendering plus one forward pass per
frame, one core, untrained BC networks of each encoder); frames/s of a car standing in the
empty town, where the picture repeats and the agent keeps its last answer
(arl.drive.agent.LastAnswer), against the same frames with every answer computed; the
benchmark's episodes of an affordance agent on each encoder driven ``batch`` cars in
lockstep (arl.drive.benchmark) against one at a time, and against the simulator alone on
the same routes (the central camera rendered, the ground-truth controller, no model: what
no batching can beat), alternated in one run; and the wall time of the whole ground-truth
benchmark (2 towns x 3 traffic levels x 25 routes x 2 weather sets = 300 episodes), which
renders nothing and runs in ``workers`` processes. ``--against REF`` instead times the
batched and one-at-a-time figures against the one-at-a-time figure of the code at a git
commit, and the standing car against that code's, alternated in one run.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path


def encoder_spec(name: str) -> dict:
    """An encoder's config by its config name (``conf/encoder/NAME.yaml``, as arl-train's
    ``encoder=NAME``: ``tiny_grid`` is ``tiny`` with a grid), else by its plugin name."""
    from omegaconf import OmegaConf

    from arl.config import conf_dir

    path = Path(conf_dir()) / "encoder" / f"{name}.yaml"
    return OmegaConf.to_container(OmegaConf.load(path)) if path.is_file() else {"name": name}


def build_encoder(name: str):
    from arl.config import build_plugin

    return build_plugin("encoders", encoder_spec(name))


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


def driving_affordance_model(encoder: str, mode: str = "linear"):
    """An untrained affordance model whose hazards are off and whose angle is small: its
    car drives and steers on its pictures, where a hazard would stand it at the start (the
    kept answer skipping the model) and a large angle hold the wheel at full lock."""
    import torch

    from arl.drive.controller import NEEDED
    from arl.probe.model import AffordanceModel, affordances_by_name

    torch.manual_seed(0)
    spec = encoder_spec(encoder)
    model = AffordanceModel(build_encoder(encoder), spec, affordances_by_name(NEEDED), mode).eval()
    with torch.no_grad():
        for name in ("pedestrian_hazard", "vehicle_hazard", "red_light"):
            last = [m for m in model.heads[name].modules() if isinstance(m, torch.nn.Linear)][-1]
            last.bias.copy_(torch.tensor([10.0, -10.0]))
        for p in model.heads["relative_angle"].parameters():
            p.mul_(0.05)
    return model


def lockstep_frames_per_s(condition, batch: int) -> tuple[float, list]:
    """Frames/s of the condition's episodes in one process on one thread, ``batch`` cars
    in lockstep, their envs and agents built before the clock starts."""
    import torch

    from arl.drive.benchmark import WorkerState

    torch.set_num_threads(1)
    state, episodes = WorkerState(), condition.episodes()
    for k in range(min(state.slots(condition, batch), len(episodes))):
        state.env_and_agent(condition, k)
    t0 = time.perf_counter()
    driven = state.drive_many(condition, episodes, batch)
    return sum(e.steps for e in driven) / (time.perf_counter() - t0), driven


def batched_figures(encoder: str, batch: int, repeats: int, routes: int = 8, max_steps: int = 100) -> dict:
    import tempfile
    from dataclasses import asdict, replace

    with tempfile.TemporaryDirectory() as tmp:
        condition = lockstep_condition(encoder, tmp, routes, max_steps)
        simulator = replace(condition, agent=affordance_agent())
        rates: dict[str, list[float]] = {"batched": [], "one_at_a_time": [], "simulator": []}
        same = True
        for _ in range(repeats):  # alternated, so that a drift of the host's speed falls on all three
            one, alone = lockstep_frames_per_s(condition, 1)
            many, together = lockstep_frames_per_s(condition, batch)
            rates["one_at_a_time"].append(one)
            rates["batched"].append(many)
            rates["simulator"].append(camera_simulator_frames_per_s(simulator))
            same &= [(asdict(e) | {"wall_s": 0, "cpu_s": 0}) for e in alone] == \
                [(asdict(e) | {"wall_s": 0, "cpu_s": 0}) for e in together]
    med = {k: statistics.median(v) for k, v in rates.items()}
    return {"name": "drive_batched", "encoder": encoder, "batch": batch, "frames_per_s": med["batched"],
            "one_at_a_time_frames_per_s": med["one_at_a_time"], "simulator_frames_per_s": med["simulator"],
            "speedup": med["batched"] / med["one_at_a_time"], "of_simulator": med["batched"] / med["simulator"],
            "same_episodes": same, "frames": sum(e.steps for e in alone), "repeats": repeats}


def camera_simulator_frames_per_s(condition) -> float:
    """The condition's episodes with the central camera rendered for nobody: the
    ground-truth controller drives, as fast as a camera car could ever go."""
    from arl.drive.agent import build_agent
    from arl.drive.episode import make_env, run_episode
    from arl.drive.routes import route_spec
    from arl.sim.sensor import CENTRAL

    c = condition
    env, agent = make_env(c.town, c.traffic, [CENTRAL], c.max_steps), build_agent(c.agent)
    t0 = time.perf_counter()
    steps = sum(run_episode(env, agent, c.town, c.traffic, r, route_spec(c.town, r, c.max_route_m), w, seed, k).steps
                for r, k, w, seed in c.episodes())
    return steps / (time.perf_counter() - t0)


def affordance_agent(affordances: str = "ground_truth", model_ckpt: str | None = None) -> dict:
    """The committed affordance agent's config (conf/agent/affordances.yaml)."""
    from omegaconf import OmegaConf

    from arl.config import conf_dir

    agent = OmegaConf.load(f"{conf_dir()}/agent/affordances.yaml")
    agent.affordances, agent.model_ckpt = affordances, model_ckpt
    return OmegaConf.to_container(agent, resolve=True)


def full_benchmark_s(workers: int = 2, routes: int = 25) -> dict:
    from arl.drive.benchmark import Condition, run_conditions
    from arl.sim.scene import TRAFFIC

    agent = affordance_agent()
    conditions = [Condition(agent=agent, town=town, traffic=traffic, weather=weather, routes=list(range(routes)))
                  for town in ("town01", "town02") for traffic in TRAFFIC for weather in ("train", "new")]
    t0 = time.perf_counter()
    episodes = run_conditions(conditions, workers)
    flat = [e for eps in episodes for e in eps]
    # cpu_s / workers: the wall time the same run takes on that many idle cores
    return {"seconds": time.perf_counter() - t0, "episodes": len(flat), "steps": sum(e.steps for e in flat),
            "cpu_s": sum(e.cpu_s for e in flat), "cpu_s_per_worker": sum(e.cpu_s for e in flat) / workers}


FIGURE = {
    "one_at_a_time": "from arl.bench.drive import model_frames_per_s as f; print(f({encoder!r}, {frames}))",
    "standing": "from arl.bench.drive import standing_frames_per_s as f; print(f({encoder!r}, {frames}, True))",
    "batched": "from arl.bench.drive import batched_lockstep_frames_per_s as f; "
               "print(f({encoder!r}, {batch}, {routes}, {max_steps}))",
}


def batched_lockstep_frames_per_s(encoder: str, batch: int, routes: int = 8, max_steps: int = 100) -> float:
    """``batched_figures``' lockstep figure alone (what ``against_figures`` times in this code)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        return lockstep_frames_per_s(lockstep_condition(encoder, tmp, routes, max_steps), batch)[0]


def lockstep_condition(encoder: str, folder: str, routes: int, max_steps: int):
    """Town01's regular traffic on the first ``routes`` routes, driven by the driving
    affordance model on ``encoder``, saved into ``folder``."""
    from arl.drive.benchmark import Condition

    driving_affordance_model(encoder).save(Path(folder))
    return Condition(agent=affordance_agent("model", folder), town="town01", traffic="regular",
                     routes=list(range(routes)), weathers_per_route="one", max_steps=max_steps)


def _figure_in(root: Path, what: str, **kw) -> float:
    """One figure timed in a fresh interpreter on the code under ``root``, so that both arms
    of ``against_figures`` start alike."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": str(root), "SDL_VIDEODRIVER": "offscreen"}
    out = subprocess.run([sys.executable, "-c", FIGURE[what].format(**kw)], env=env, cwd=root, capture_output=True,
                         text=True)
    if out.returncode != 0:
        tail = (out.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise RuntimeError(f"{what} at {root}: {tail}")
    return float(out.stdout.strip().splitlines()[-1])


def against_figures(ref: str, encoder: str, batch: int, repeats: int, frames: int = 200, routes: int = 8,
                    max_steps: int = 100) -> dict:
    """This code's batched lockstep and one-at-a-time frames/s against the one-at-a-time
    frames/s of the code at git ``ref`` (say, the commit an issue's "today" names),
    alternated in one run: a goal such as "3x today's frames/s" is a ratio to code that is
    no longer here. ``ref`` is checked out in a temporary git worktree of this checkout."""
    import subprocess
    import tempfile

    from arl.config import ConfigError

    here = Path(__file__).resolve().parents[2]
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "ref"
        made = subprocess.run(["git", "-C", str(here), "worktree", "add", "--detach", "-f", str(tree), ref],
                              capture_output=True, text=True)
        if made.returncode != 0:
            tail = (made.stderr.strip().splitlines() or ["(no output)"])[-1]
            raise ConfigError(f"--against {ref}: no git commit to check out in {here} ({tail})")
        try:
            rates: dict[str, list[float]] = {"ref": [], "one_at_a_time": [], "lockstep_of_one": [], "batched": [],
                                             "ref_standing": [], "standing": []}
            for _ in range(repeats):  # alternated, so that a drift of the host's speed falls on all six
                for key, root, what in (("ref", tree, "one_at_a_time"), ("one_at_a_time", here, "one_at_a_time"),
                                        ("ref_standing", tree, "standing"), ("standing", here, "standing")):
                    rates[key].append(_figure_in(root, what, encoder=encoder, frames=frames))
                for key, size in (("lockstep_of_one", 1), ("batched", batch)):
                    rates[key].append(_figure_in(here, "batched", encoder=encoder, batch=size, routes=routes,
                                                 max_steps=max_steps))
        finally:
            subprocess.run(["git", "-C", str(here), "worktree", "remove", "--force", str(tree)], capture_output=True)
    med = {k: statistics.median(v) for k, v in rates.items()}
    # speedup: the batched lockstep's episodes against the ref's one car on its own route;
    # by_parts: the same model-driven car now against then, times batching's gain on the
    # lockstep's own episodes (the two workloads differ in route and heads, not in encoder)
    return {"name": "drive_against", "ref": ref, "encoder": encoder, "batch": batch,
            "ref_frames_per_s": med["ref"], "one_at_a_time_frames_per_s": med["one_at_a_time"],
            "lockstep_of_one_frames_per_s": med["lockstep_of_one"], "frames_per_s": med["batched"],
            "speedup": med["batched"] / med["ref"], "one_at_a_time_speedup": med["one_at_a_time"] / med["ref"],
            "batching_speedup": med["batched"] / med["lockstep_of_one"],
            "by_parts": med["one_at_a_time"] / med["ref"] * med["batched"] / med["lockstep_of_one"],
            "ref_standing_frames_per_s": med["ref_standing"], "standing_frames_per_s": med["standing"],
            "standing_speedup": med["standing"] / med["ref_standing"], "repeats": repeats}


def run(encoders=("tiny", "resnet34"), frames: int = 200, repeats: int = 3, workers: int = 2, full: bool = True,
        batch: int = 8, routes: int = 8, max_steps: int = 100, against: str | None = None):
    if against:
        for encoder in encoders:
            yield against_figures(against, encoder, batch, repeats, frames, routes, max_steps)
        return
    for encoder in encoders:
        yield batched_figures(encoder, batch, repeats, routes, max_steps)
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
