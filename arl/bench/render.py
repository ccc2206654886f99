"""``arl bench render``: the renderer's cost, per sensor and against stock highway-env.

Two figures:

- :func:`run_render_bench`: how long one render takes per sensor, in the NoCrash
  traffic densities. Timed on frames of an expert-driven episode in a real town when
  the world imports (else on the fixture town with the ego driving along a lane), so
  the view changes every frame as in collection. The median over frames is reported,
  after one warm-up render per sensor (which builds its weather tables). The three
  cameras of one frame are rendered back to back, as a collector does, so they share
  the per-frame work.
- :func:`versus_highway_env`: frames/s of an ARL-Town env step with the three 88x200
  RGB cameras, the labels and the expert (what a collection worker gets) against
  stock highway-env's ``intersection-v0`` with one 200x88 grayscale image, the two
  timed in turn in every repeat (a slow spell of a shared machine then hits both), the
  ratio of the medians reported.
"""

from __future__ import annotations

import os
import statistics
import time
import warnings
from dataclasses import replace

import numpy as np

from arl.plugins.towns.town01 import TOWN01
from arl.sim.render import fixtures

TRAFFIC = TOWN01.presets()  # the densities are town01's own (the fixture town has none)
CAMERAS = ("central", "left", "right")


def _sensors() -> dict:
    from arl.sim.sensor import build_sensor

    return {name: build_sensor(name)[0] for name in ("central", "left", "right", "bev")}


def _fixture_stream(traffic: str, frames: int, seed: int):
    static = fixtures.demo_scene()
    base = fixtures.traffic(static, *TRAFFIC[traffic], seed=seed)
    return static, [replace(base, ego=np.array([-60.0 + i, -fixtures.HALF / 2, 0, 5, 4.5], np.float32),
                            time_s=0.05 * i) for i in range(frames)]


def _world_stream(town: str, traffic: str, frames: int, seed: int):
    from arl.sim.world import World

    world = World(town, traffic)
    world.reset(seed)
    out = []
    for _ in range(frames):
        for _ in range(4):  # 0.2 s apart
            world.step(world.expert_action())
        out.append(world.frame_state())
    return world.static, out


def run_render_bench(traffic: tuple[str, ...] = ("regular", "dense"), frames: int = 40,
                     weather: str = "clear_noon", town: str | None = "town01", seed: int = 0) -> dict:
    """{traffic: {sensor: ms per render, "all_cameras_ms", "fps_3cams"}, "scene": ...}.

    ``town=None`` (or a world that does not import) times the fixture town instead.
    """
    out = {}
    for name in traffic:
        try:
            if town is None:
                raise ImportError("no town asked for")
            static, stream = _world_stream(town, name, frames, seed)
            out["scene"] = town
        except ImportError:
            static, stream = _fixture_stream(name, frames, seed)
            out["scene"] = "fixture"
        sensors = _sensors()
        for s in sensors.values():
            s.setup(static)
            s.render(stream[0], weather)
        times = {k: [] for k in sensors}
        for f in stream:
            for sname, s in sensors.items():
                t = time.perf_counter()
                s.render(f, weather)
                times[sname].append(time.perf_counter() - t)
        row = {k: round(float(np.median(v)) * 1e3, 3) for k, v in times.items()}
        cams = row["central"] + row["left"] + row["right"]
        row["all_cameras_ms"] = round(cams, 3)
        row["fps_3cams"] = round(1e3 / cams, 1)
        out[name] = row
    return out


def _stepper(env, act):
    """A function stepping ``env`` ``n`` frames (resetting where an episode ends)."""
    def steps(n: int) -> int:
        for _ in range(n):
            _, _, terminated, truncated, _ = env.step(act())
            if terminated or truncated:
                env.reset()
        return n
    return steps


def _compiled(fn, on: bool):
    """``fn`` run with the renderer's compiled kernels on or off (arl.sim.render.kernels)."""
    from arl.sim.render import kernels

    def run(n: int) -> int:
        saved, kernels.AVAILABLE = kernels.AVAILABLE, on
        try:
            return fn(n)
        finally:
            kernels.AVAILABLE = saved
    return run


def arl_env(town: str = "town01", traffic: str = "regular", weather: str = "clear_noon", seed: int = 0):
    from arl.sim.envs import TownEnv

    env = TownEnv(town=town, traffic=traffic, weather=weather, sensors=list(CAMERAS),
                  terminate_on_collision=False, route_min_m=400.0)
    env.reset(seed=seed)
    return env, _stepper(env, env.expert_action)


def highway_env(seed: int = 0, policy_frequency: int | None = None):
    """Stock ``intersection-v0`` observing one 200x88 grayscale image (offscreen pygame);
    ``policy_frequency``: steps per simulated second (stock: 1, i.e. 15 simulation steps
    per image; 15: one simulation step per image, as ARL-Town's 20 Hz frames)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
    import gymnasium as gym
    import highway_env  # noqa: F401  (registers the ids)

    config = {"observation": {"type": "GrayscaleObservation", "observation_shape": (200, 88), "stack_size": 1,
                              "weights": [0.2989, 0.5870, 0.1140]}}
    if policy_frequency:
        config["policy_frequency"] = policy_frequency
    with warnings.catch_warnings():  # the yardstick is v0, which gymnasium calls out of date
        warnings.simplefilter("ignore", DeprecationWarning)
        env = gym.make("intersection-v0", config=config)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    return env, _stepper(env, env.action_space.sample)


def _renders(env, step):
    """Render-only: the three cameras on the env's current frame, a step between renders
    (untimed); the step's own observation drew that frame, so the cameras forget it first."""
    cams = list(env.sensors.values())

    def run(n: int) -> float:
        spent = 0.0
        for _ in range(n):
            step(1)
            frame = env.world.frame_state()
            for cam in cams:
                cam.view.forget()
            t0 = time.perf_counter()
            for cam in cams:
                cam.render(frame, env.weather)
            spent += time.perf_counter() - t0
        return spent
    return run


def _observes(env, step):
    """Render-only: highway-env's observation (its pygame road, vehicles, grayscale conversion)."""
    observation = env.unwrapped.observation_type

    def run(n: int) -> float:
        spent = 0.0
        for _ in range(n):
            step(1)
            t0 = time.perf_counter()
            observation.observe()
            spent += time.perf_counter() - t0
        return spent
    return run


def versus_highway_env(repeats: int = 5, seconds: float = 1.5, town: str = "town01", traffic: str = "regular",
                       weather: str = "clear_noon", seed: int = 0) -> dict:
    """Frames/s of ARL-Town's env with three cameras (compiled kernels and numpy path) and
    of stock intersection-v0, all timed in turn in every repeat; ratios of the medians.

    ``stock``: intersection-v0 as shipped (one image per 15 simulation steps);
    ``per_sim_step``: policy_frequency 15 (one simulation step per image, as ARL-Town);
    ``render_only``: the three cameras' renders against highway-env's observe() alone.
    Each repeat steps each side for about ``seconds``.
    """
    from arl.sim.render import kernels

    env, arl = arl_env(town, traffic, weather, seed)
    stock_env, stock = highway_env(seed)
    sim_env, per_step = highway_env(seed + 1, policy_frequency=15)
    compiled = kernels.ready()
    steps = {"arl_3cams": _compiled(arl, compiled), "arl_3cams_numpy": _compiled(arl, False),
             "highway_env_stock": stock, "highway_env_per_sim_step": per_step}
    renders = {"arl_3cams_render": _compiled(_renders(env, arl), compiled),
               "arl_3cams_render_numpy": _compiled(_renders(env, arl), False),
               "highway_env_observe": _observes(sim_env, per_step)}
    n = {}
    for name, fn in steps.items():  # warm-up (compiles, weather tables), and the frames that fill ``seconds``
        fn(3)
        t0 = time.perf_counter()
        fn(5)
        n[name] = max(5, int(seconds * 5 / (time.perf_counter() - t0)))
    for name, fn in renders.items():
        fn(3)
        n[name] = 40
    rates = {name: [] for name in (*steps, *renders)}
    for _ in range(repeats):
        for name, fn in steps.items():
            t0 = time.perf_counter()
            fn(n[name])
            rates[name].append(n[name] / (time.perf_counter() - t0))
        for name, fn in renders.items():
            rates[name].append(n[name] / fn(n[name]))
    med = {name: statistics.median(r) for name, r in rates.items()}

    def ratio(a, b):
        per = [x / y for x, y in zip(rates[a], rates[b])]
        return {"ratio": round(med[a] / med[b], 3), "min": round(min(per), 3), "max": round(max(per), 3)}

    return {"name": "render_vs_highway_env", "town": town, "traffic": traffic, "weather": weather,
            "compiled": compiled, "fps": {k: round(v, 2) for k, v in med.items()},
            "stock": ratio("arl_3cams", "highway_env_stock"),
            "stock_numpy": ratio("arl_3cams_numpy", "highway_env_stock"),
            "per_sim_step": ratio("arl_3cams", "highway_env_per_sim_step"),
            "per_sim_step_numpy": ratio("arl_3cams_numpy", "highway_env_per_sim_step"),
            "render_only": ratio("arl_3cams_render", "highway_env_observe"),
            "render_only_numpy": ratio("arl_3cams_render_numpy", "highway_env_observe"),
            "compiled_over_numpy_step": ratio("arl_3cams", "arl_3cams_numpy"),
            "compiled_over_numpy_render": ratio("arl_3cams_render", "arl_3cams_render_numpy"),
            "repeats": repeats, "frames": n}


def run(repeats: int = 5):
    """The rows of ``arl bench render``: the comparison, then ms per sensor."""
    yield versus_highway_env(repeats=repeats)
    per_sensor = run_render_bench()
    scene = per_sensor.pop("scene")
    for traffic, row in per_sensor.items():
        yield {"name": "render_ms", "scene": scene, "traffic": traffic, **row}


if __name__ == "__main__":
    import json

    for r in run():
        print(json.dumps(r))
