"""``arl bench collect``: arl-collect's frames/s with 1 and 2 workers, and bytes per frame.

Compared with the simulator's own figure (same town, traffic and cameras) in the same
run, so that writing and JPEG encoding show up as the difference.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

from arl.bench.sim import run_sim_bench
from arl.config import conf_dir
from arl.data.format import read_manifest


def _collect(out: Path, workers: int, episodes: int, frames: int) -> float:
    """Frames/s of the collection loop (workers' start and town build included, the
    interpreter's start not)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from arl.collect.run import run as collect

    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=conf_dir(), version_base="1.3"):
        cfg = compose("collect", overrides=[f"out_dir={out}", f"workers={workers}", f"episodes={episodes}",
                                            f"frames_per_episode={frames}", "progress=false",
                                            "traffic=regular", "town=town01"])
    result = collect(cfg, out)
    return result["collected"] / result["seconds"]


def run(repeats: int = 3, episodes: int = 4, frames: int = 300):
    sim = statistics.median(run_sim_bench("town01", "regular", ("central", "left", "right"), frames=frames * 2,
                                          seed=r)["frames_per_s"] for r in range(repeats))
    yield {"name": "collect_sim_reference", "town": "town01", "traffic": "regular", "cameras": 3,
           "frames_per_s": sim}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            rates, size, n = [], 0, 0
            for r in range(repeats):
                out = Path(tmp) / f"w{workers}_{r}"
                rates.append(_collect(out, workers, episodes * workers, frames))
                size = sum(p.stat().st_size for p in out.glob("*.tar"))
                n = read_manifest(out)["frames"]
            per_worker = statistics.median(rates) / workers
            yield {"name": "collect", "workers": workers, "frames_per_s": statistics.median(rates),
                   "frames_per_s_per_worker": per_worker, "vs_sim": per_worker / sim,
                   "bytes_per_frame": size / n, "cameras": 3, "repeats": repeats,
                   "note": "collection loop wall time: worker start and town build included"}
