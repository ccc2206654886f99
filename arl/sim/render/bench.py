"""How long one render takes per sensor, in the NoCrash traffic densities.

Timed on frames of an expert-driven episode in a real town when the world imports
(else on the fixture town with the ego driving along a lane), so the view changes
every frame as in collection. The median over frames is reported, after one warm-up
render per sensor (which builds its weather tables). The three cameras of one frame
are rendered back to back, as a collector does, so they share the per-frame work.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from arl.sim.render import fixtures

TRAFFIC = {"empty": (0, 0), "regular": (20, 125), "dense": (100, 400)}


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


if __name__ == "__main__":
    import json

    print(json.dumps(run_render_bench(), indent=2))
