"""Training speed: images/s per encoder, and what arl-train adds over a bare loop."""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import lightning as L
import torch
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import open_dict

from arl.config import build_plugin, conf_dir
from arl.sim.sensor import CENTRAL, sensor_spec


def _batches(n: int, batch_size: int, device: str) -> list[dict]:
    g = torch.Generator().manual_seed(0)
    height, width, channels = sensor_spec(CENTRAL).shape
    out = []
    for _ in range(n):
        out.append({"image": torch.randint(0, 255, (batch_size, channels, height, width), dtype=torch.uint8,
                                           generator=g).to(device),
                    "speed": torch.rand(batch_size, generator=g).to(device) * 8,
                    "command": torch.randint(0, 4, (batch_size,), generator=g).to(device),
                    "action": torch.rand(batch_size, 3, generator=g).to(device),
                    "relative_angle": torch.zeros(batch_size).to(device), "key": [""] * batch_size})
    return out


def _compose(overrides: list[str], run_dir: str):
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=conf_dir(), version_base="1.3"):
        cfg = compose("train", overrides=[f"out_dir={run_dir}", "data.train=unused", *overrides],
                      return_hydra_config=True)
    with open_dict(cfg):
        cfg.hydra.runtime.output_dir = run_dir
    HydraConfig.instance().set_config(cfg)
    with open_dict(cfg):
        del cfg["hydra"]  # as in an app: the job's config holds no hydra node
    return cfg


def bare_step_times(objective, batches, precision_ctx) -> list[float]:
    """The same objective's loss, backward and Adam step, in a plain loop."""
    opt = objective.configure_optimizers()["optimizer"]
    objective.train()
    times = []
    objective.log = lambda *a, **k: None  # no trainer to log to
    t_prev = time.perf_counter()
    for i, batch in enumerate(batches):
        with precision_ctx():
            loss = objective.training_step(batch, i)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        if batch["image"].is_cuda:
            torch.cuda.synchronize()
        now = time.perf_counter()
        times.append(now - t_prev)
        t_prev = now
    return times


class _InMemory:
    """Ready batches as one loader (a bare list would mean several loaders to Lightning)."""

    def __init__(self, batches):
        self.batches = batches

    def __len__(self):
        return len(self.batches)

    def __iter__(self):
        return iter(self.batches)


class StepTimer(L.Callback):
    def __init__(self):
        self.times, self.t_prev = [], None

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx):
        if batch["image"].is_cuda:
            torch.cuda.synchronize()
        now = time.perf_counter()
        if self.t_prev is not None:
            self.times.append(now - self.t_prev)
        self.t_prev = now


def framework_step_times(cfg, objective, batches, run_dir: Path) -> list[float]:
    from arl.train.trainer import build_trainer

    timer = StepTimer()
    trainer = build_trainer(cfg, run_dir, max_steps=len(batches), enable_progress_bar=True)
    trainer.callbacks.append(timer)
    trainer.fit(objective, train_dataloaders=_InMemory(batches))
    return timer.times


def run(encoders=("tiny", "resnet34"), steps: int = 30, batch_size: int = 64, repeats: int = 3):
    """Yields one dict per figure; on CPU resnet34 gets a short run (it is ~3.5 images/s)."""
    device = "cuda" if torch.cuda.is_available() else "cpu"
    for enc in encoders:
        cpu_resnet = enc == "resnet34" and device == "cpu"
        bs, n = (8, 3) if cpu_resnet else (batch_size, steps)
        with tempfile.TemporaryDirectory() as tmp:
            overrides = [f"encoder={enc}", "objective=bc", f"data.batch_size={bs}",
                         f"trainer.accelerator={'gpu' if device == 'cuda' else 'cpu'}",
                         f"trainer.precision={'bf16-mixed' if device == 'cuda' else '32-true'}",
                         "trainer.log_every_n_steps=50", "callbacks.checkpoint.every_n_train_steps=100000"]
            cfg = _compose(overrides, tmp)
            L.seed_everything(0, verbose=False)
            batches = _batches(n + 2, bs, device)

            def precision():
                if device == "cuda":
                    return torch.autocast("cuda", dtype=torch.bfloat16)
                return torch.autocast("cpu", enabled=False)

            bare, lightning = [], []
            for _ in range(1 if cpu_resnet else repeats):
                objective = build_plugin("objectives", cfg.objective, build_plugin("encoders", cfg.encoder)).to(device)
                objective.encoder.to(memory_format=torch.channels_last)
                bare += bare_step_times(objective, batches, precision)[2:]
                objective = build_plugin("objectives", cfg.objective, build_plugin("encoders", cfg.encoder))
                lightning += framework_step_times(cfg, objective, batches, Path(tmp))[1:]
            b, f = statistics.median(bare), statistics.median(lightning)
            yield {"name": f"train_{enc}_bc", "device": device, "batch_size": bs,
                   "images_per_s": bs / f, "bare_images_per_s": bs / b,
                   "step_ms": f * 1e3, "bare_step_ms": b * 1e3, "framework_overhead": f / b - 1,
                   "steps_timed": len(lightning), "precision": cfg.trainer.precision,
                   "threads": torch.get_num_threads()}
