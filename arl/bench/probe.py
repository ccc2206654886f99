"""``arl bench probe``: a linear probe on 36,000 cached 512-d features (the paper's 1 %
labelled set) with the paper's 20k iterations, feature extraction images/s, and the
fine-tuning's photometric jitter of a batch with the compiled hue shift against
torchvision's, beside the fine-tuning step it goes with."""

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
    yield _jitter(repeats)


def _jitter(repeats: int, batch: int = 120) -> dict:
    """The cpu scale's jitter (conf/scale/cpu.yaml: photometric, gamma 0.5) of one batch of
    88x200 frames, the hue shift compiled (arl.probe.hue) and torchvision's, alternated
    with a fine-tuning step of the tiny_grid heads on the same batch."""
    import arl.probe.hue
    from arl.bench.drive import driving_affordance_model
    from arl.probe.augment import Photometric

    g = torch.Generator().manual_seed(0)
    image = torch.randint(0, 256, (batch, 3, 88, 200), dtype=torch.uint8, generator=g)
    speed, command = torch.rand(batch, generator=g), torch.randint(0, 4, (batch,), generator=g)
    jitter = Photometric(0.4, 0.4, 0.4, 0.05, 0.0, gamma=0.5)
    model = driving_affordance_model("tiny_grid", "finetune").train()
    optimiser = torch.optim.Adam(model.parameters(), 1e-4)

    def step() -> None:
        loss = sum(v.float().mean() for v in model(image.float() / 255, speed, command).values())
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()

    compiled = arl.probe.hue.numba_imports
    paths = {"compiled": compiled, "torchvision": lambda: False}
    times: dict[str, list[float]] = {"compiled": [], "torchvision": [], "step": []}
    try:
        for r in range(repeats + 1):  # the first round compiles and warms up, untimed
            for name, path in paths.items():
                arl.probe.hue.numba_imports = path
                t0 = time.perf_counter()
                jitter(image, torch.Generator().manual_seed(r))
                times[name].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            step()
            times["step"].append(time.perf_counter() - t0)
    finally:
        arl.probe.hue.numba_imports = compiled
    ms = {k: 1e3 * statistics.median(v[1:]) for k, v in times.items()}
    return {"name": "probe_jitter", "batch": batch, "compiled_ms": ms["compiled"], "torchvision_ms": ms["torchvision"],
            "step_ms": ms["step"], "speedup": ms["torchvision"] / ms["compiled"],
            "step_speedup": (ms["step"] + ms["torchvision"]) / (ms["step"] + ms["compiled"]), "repeats": repeats,
            "compiled": compiled(), "threads": torch.get_num_threads()}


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
