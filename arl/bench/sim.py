"""``arl bench sim``: the simulator's frames/s per core over towns, traffic and cameras."""

from __future__ import annotations

import statistics

CAMERAS = ("central", "left", "right")


def run(repeats: int = 3, frames: int = 1000):
    from arl.sim.bench import run_sim_bench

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
