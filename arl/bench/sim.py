"""``arl bench sim``: the simulator's frames/s per core over towns, traffic and cameras.

Frames are timed through the gym env, so the figure is what a collection worker gets
(observation building included); with ``sensors=[]`` nothing is rendered. Sensors are
looked up in the ``arl.sensors`` registry by name.
"""

from __future__ import annotations

import resource
import statistics
import time

from arl.sim.envs import TownEnv

CAMERAS = ("central", "left", "right")


def run_sim_bench(town: str = "town01", traffic: str = "regular", sensors=(), frames: int = 2000,
                  seed: int = 0) -> dict:
    env = TownEnv(town=town, traffic=traffic, sensors=list(sensors), terminate_on_collision=False,
                  route_min_m=400.0)
    env.reset(seed=seed)
    done, n, t0, c0 = False, 0, time.perf_counter(), time.process_time()
    while n < frames:
        if done:
            env.reset()
        _, _, terminated, truncated, _ = env.step(env.expert_action())
        done = terminated or truncated
        n += 1
    elapsed = time.perf_counter() - t0
    cpu = time.process_time() - c0
    return {
        "town": town,
        "traffic": traffic,
        "cameras": len(sensors),
        "frames_per_s": n / elapsed,
        "frames_per_cpu_s": n / cpu,  # steadier than wall time on a shared machine
        "peak_mem_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def run(repeats: int = 3, frames: int = 1000):
    for town in ("town01", "town02"):
        for traffic in ("regular", "dense"):
            for sensors in ((), CAMERAS):
                rows = [run_sim_bench(town, traffic, sensors, frames=frames, seed=r) for r in range(repeats)]
                yield {"name": "sim", "town": town, "traffic": traffic, "cameras": len(sensors),
                       "frames_per_s": statistics.median(r["frames_per_s"] for r in rows),
                       "frames_per_cpu_s": statistics.median(r["frames_per_cpu_s"] for r in rows),
                       "min": min(r["frames_per_s"] for r in rows), "max": max(r["frames_per_s"] for r in rows),
                       "repeats": repeats, "frames": frames,
                       "peak_mem_mb": max(r["peak_mem_mb"] for r in rows)}
