"""``arl bench probe``: a linear probe on 36,000 cached 512-d features (the paper's 1 %
labelled set) with the paper's 20k iterations, and feature extraction images/s."""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import torch

from arl.config import build_plugin
from arl.probe.fit import fit_linear
from arl.probe.model import AffordanceModel, affordances_by_name

FOUR = ("pedestrian_hazard", "vehicle_hazard", "red_light", "relative_angle")


def run(repeats: int = 3, frames: int = 36_000, steps: int = 20_000):
    g = torch.Generator().manual_seed(0)
    train = {"z": torch.randn(frames, 512, generator=g),
             "labels": {**{n: torch.randint(0, 2, (frames,), generator=g) for n in FOUR[:3]},
                        "relative_angle": torch.randn(frames, generator=g) * 0.1}}
    times = []
    for r in range(repeats):
        model = AffordanceModel(build_plugin("encoders", {"name": "tiny"}), {"name": "tiny"},
                                affordances_by_name(FOUR), "linear")
        t0 = time.perf_counter()
        fit_linear(model, train, steps=steps, batch_size=120, lr=2e-4, lr_milestones=[75_000], lr_gamma=0.5,
                   seed=r, progress=False)
        times.append(time.perf_counter() - t0)
    yield {"name": "probe_linear", "frames": frames, "steps": steps, "batch_size": 120,
           "seconds": statistics.median(times), "min": min(times), "max": max(times), "repeats": repeats}
    yield from _extraction(repeats)


def _extraction(repeats: int):
    from arl.data.synthetic import make_dataset
    from arl.probe.features import extract

    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "data"
        make_dataset(data, episodes=4, frames_per_episode=250, episodes_per_shard=1)
        for name in ("tiny", "resnet34"):
            encoder = build_plugin("encoders", {"name": name})
            rates = [extract(encoder, str(data), affordances_by_name(FOUR), progress=False)["images_per_s"]
                     for _ in range(repeats if name == "tiny" else 1)]
            yield {"name": f"probe_features_{name}", "images_per_s": statistics.median(rates), "frames": 1000,
                   "repeats": len(rates), "device": "cpu", "threads": torch.get_num_threads()}
