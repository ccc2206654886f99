"""``arl bench train``: training images/s, and what arl-train adds over a bare loop.

Two measurements, both against the bare step of the same objective (loss, backward and
Adam step in a plain loop, on batches already on the device), timed in the same run:

- without ``data``: arl-train's Lightning loop over ready in-memory batches (the
  framework's own overhead);
- with ``data`` (a dataset folder): the ``arl-train`` command itself, in a process of
  its own, reading the shards with its loader, for every objective, precision, compile
  mode and decode place asked for (the framework's and the loader's overhead together).

Throughput is timed in windows of steps (``arl.bench.windows``); images are those the
encoder sees (a pair counts two).
"""

from __future__ import annotations

import contextlib
import itertools
import json
import shlex
import statistics
import sys
import tempfile
from pathlib import Path

import lightning as L
import torch
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import open_dict

from arl.bench.commands import failure, run_logged
from arl.bench.windows import StepWindows, Windows, images_in
from arl.config import build_plugin, conf_dir
from arl.nn.compile import compile_encoder, compile_mode
from arl.sim.sensor import CENTRAL, sensor_spec


def _frames(batch_size: int, g: torch.Generator, device: str) -> dict:
    height, width, channels = sensor_spec(CENTRAL).shape
    return {"image": torch.randint(0, 255, (batch_size, channels, height, width), dtype=torch.uint8,
                                   generator=g).to(device),
            "speed": torch.rand(batch_size, generator=g).to(device) * 8,
            "command": torch.randint(0, 4, (batch_size,), generator=g).to(device),
            "action": torch.rand(batch_size, 3, generator=g).to(device),
            "relative_angle": torch.zeros(batch_size).to(device), "key": [""] * batch_size}


def _batches(n: int, batch_size: int, device: str, pairs: bool = False) -> list[dict]:
    g = torch.Generator().manual_seed(0)
    if pairs:
        return [{"t": _frames(batch_size, g, device), "tk": _frames(batch_size, g, device), "key": [""] * batch_size}
                for _ in range(n)]
    return [_frames(batch_size, g, device) for _ in range(n)]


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


def precision_context(precision: str, device: torch.device):
    """What Lightning's precision plugin does around a step: bf16 autocast, or nothing."""
    if precision == "bf16-mixed":
        return torch.autocast(device.type, dtype=torch.bfloat16)
    return contextlib.nullcontext()


def _objective(cfg, device: torch.device):
    objective = build_plugin("objectives", cfg.objective, build_plugin("encoders", cfg.encoder)).to(device)
    mode = compile_mode(cfg.compile)
    if mode:
        compile_encoder(objective.encoder, mode)
    return objective


def bare_rates(cfg, device: torch.device, windows: Windows, batch_size: int) -> list[float]:
    """Images/s per window of the objective's step in a plain loop (cuDNN benchmark as the trainer sets it)."""
    torch.backends.cudnn.benchmark = bool(cfg.trainer.get("benchmark"))
    objective = _objective(cfg, device)
    batches = _batches(4, batch_size, str(device), objective.needs_pairs)
    opt = objective.configure_optimizers()["optimizer"]
    objective.train()
    objective.log = lambda *a, **k: None  # no trainer to log to
    for i, batch in zip(range(windows.total_steps), itertools.cycle(batches)):
        with precision_context(cfg.trainer.precision, device):
            loss = objective.training_step(batch, i)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        windows.step(i + 1, device)
    rates = windows.rates(images_in(batches[0]))
    del objective, opt, batches
    if device.type == "cuda":
        torch.cuda.empty_cache()
    return rates


class _InMemory:
    """Ready batches as one loader (a bare list would mean several loaders to Lightning)."""

    def __init__(self, batches, steps: int):
        self.batches, self.steps = batches, steps

    def __len__(self):
        return self.steps

    def __iter__(self):
        return itertools.islice(itertools.cycle(self.batches), self.steps)


def framework_rates(cfg, device: torch.device, windows: Windows, batch_size: int, run_dir: Path) -> dict:
    """arl-train's trainer and callbacks over in-memory batches, timed by StepWindows."""
    from arl.train.trainer import build_trainer

    objective = _objective(cfg, torch.device("cpu"))
    batches = _batches(4, batch_size, str(device), objective.needs_pairs)
    timer = StepWindows(str(run_dir / "step_windows.json"), windows.warmup, windows.windows, windows.steps_per_window)
    trainer = build_trainer(cfg, run_dir, max_steps=windows.total_steps + 1, enable_progress_bar=True)
    trainer.callbacks.append(timer)
    trainer.fit(objective, train_dataloaders=_InMemory(batches, windows.total_steps + 1))
    return json.loads(timer.path.read_text())


def _accelerator(device: str) -> str:
    return "gpu" if device == "cuda" else "cpu"


def in_memory(encoders=("tiny", "resnet34"), steps: int = 30, batch_size: int = 64, repeats: int = 3,
              device: str | None = None):
    """Lightning over in-memory batches against the bare loop; resnet34 on a CPU gets a
    short run (it trains ~30 images/s on 2 cores)."""
    device = device or ("cuda" if torch.cuda.is_available() else "cpu")
    for enc in encoders:
        cpu_resnet = enc == "resnet34" and device == "cpu"
        bs = 8 if cpu_resnet else batch_size
        win = dict(warmup=1, windows=repeats, steps_per_window=1) if cpu_resnet else \
            dict(warmup=2, windows=repeats, steps_per_window=max(1, steps // repeats))
        with tempfile.TemporaryDirectory() as tmp:
            overrides = [f"encoder={enc}", "objective=bc", f"data.batch_size={bs}",
                         f"trainer.accelerator={_accelerator(device)}",
                         f"trainer.precision={'bf16-mixed' if device == 'cuda' else '32-true'}",
                         "trainer.log_every_n_steps=50", "callbacks.checkpoint.every_n_train_steps=100000"]
            cfg = _compose(overrides, tmp)
            L.seed_everything(0, verbose=False)
            bare = statistics.median(bare_rates(cfg, torch.device(device), Windows(**win), bs))
            framework = statistics.median(framework_rates(cfg, torch.device(device), Windows(**win), bs,
                                                          Path(tmp))["images_per_s"])
            yield {"name": f"train_{enc}_bc", "device": device, "batch_size": bs,
                   "images_per_s": framework, "bare_images_per_s": bare,
                   "step_ms": bs / framework * 1e3, "bare_step_ms": bs / bare * 1e3,
                   "framework_overhead": bare / framework - 1, "steps_timed": win["windows"] * win["steps_per_window"],
                   "precision": cfg.trainer.precision, "threads": torch.get_num_threads()}


def _case_overrides(encoder, objective, precision, compile_, trainer, batch_size) -> list[str]:
    return [f"encoder={encoder}", f"objective={objective}", f"trainer={trainer}", f"trainer.precision={precision}",
            f"compile={compile_}", f"data.batch_size={batch_size}"]


def arl_train_run(data: str, overrides: list[str], windows: Windows, run_dir: Path) -> dict:
    """One ``arl-train`` run in its own process, with StepWindows added to its callbacks."""
    timer = run_dir / "step_windows.json"
    args = ["arl-train", *overrides, f"data.train={data}", f"out_dir={run_dir}",
            f"trainer.max_steps={windows.total_steps + 1}", "callbacks.checkpoint.every_n_train_steps=1000000",
            "+callbacks.step_timer._target_=arl.bench.windows.StepWindows", f"+callbacks.step_timer.path={timer}",
            f"+callbacks.step_timer.warmup={windows.warmup}", f"+callbacks.step_timer.windows={windows.windows}",
            f"+callbacks.step_timer.steps_per_window={windows.steps_per_window}"]
    seconds = run_logged(args, run_dir / "arl-train.log")
    return {**json.loads(timer.read_text()), "seconds": seconds, "command": shlex.join(args)}


def through_arl_train(data: str, encoder: str = "resnet34", objectives=("bc",), precisions=None, compiles=("false",),
                      decodes=("workers",), batch_size: int = 120, workers: str = "auto",
                      cameras=("central", "left", "right"), device: str | None = None, warmup: int = 20,
                      windows: int = 3, steps_per_window: int = 50, out: str | None = None):
    """Per case: arl-train with the shard loader, then the bare step of the same model.
    A case that fails (a compiler missing for torch.compile, say) is a row with ``ok:
    false`` and its error, and the next case runs."""
    device = device or ("cuda" if torch.cuda.is_available() else "cpu")
    trainer = "gpu" if device == "cuda" else "cpu"
    precisions = precisions or (["bf16-mixed"] if device == "cuda" else ["32-true"])
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(out or tmp)
        for objective, precision, compile_, decode in itertools.product(objectives, precisions, compiles, decodes):
            case = {"name": "train_arl", "encoder": encoder, "objective": objective, "precision": precision,
                    "compile": compile_, "decode": decode, "device": device, "batch_size": batch_size,
                    "workers": workers, "cameras": len(cameras), "windows": windows,
                    "steps_per_window": steps_per_window, "warmup": warmup}
            try:
                row = {**case, "ok": True, **_case(data, case, trainer, cameras, root)}
            except Exception as exc:  # noqa: BLE001  one case's failure is its row; the others still run
                row = {**case, "ok": False, "error": failure(exc)}
                print(f"train: {objective} {precision} compile={compile_} {decode}: FAILED {row['error']}",
                      file=sys.stderr, flush=True)
            yield row


def _case(data: str, case: dict, trainer: str, cameras, root: Path) -> dict:
    name = f"{case['objective']}_{case['precision']}_compile-{case['compile']}_{case['decode']}"
    overrides = _case_overrides(case["encoder"], case["objective"], case["precision"], case["compile"], trainer,
                                case["batch_size"])
    data_overrides = [f"data.num_workers={case['workers']}", f"data.cameras=[{','.join(cameras)}]",
                      f"data.decode={case['decode']}"]
    win = dict(warmup=case["warmup"], windows=case["windows"], steps_per_window=case["steps_per_window"])
    print(f"train: {name}: arl-train ...", file=sys.stderr, flush=True)
    run = arl_train_run(data, overrides + data_overrides, Windows(**win), root / name)
    print(f"train: {name}: bare step ...", file=sys.stderr, flush=True)
    cfg = _compose(overrides, str(root / f"{name}_bare"))
    L.seed_everything(0, verbose=False)
    bare = statistics.median(bare_rates(cfg, torch.device(case["device"]), Windows(**win), case["batch_size"]))
    arl = statistics.median(run["images_per_s"])
    print(f"train: {name}: {arl:,.0f} images/s, bare {bare:,.0f} (overhead {bare / arl - 1:+.1%})",
          file=sys.stderr, flush=True)
    return {"images_per_step": run["images_per_step"], "images_per_s": arl, "min": min(run["images_per_s"]),
            "max": max(run["images_per_s"]), "bare_images_per_s": bare, "vs_bare": arl / bare,
            "framework_overhead": bare / arl - 1, "wait_ms": run["wait_ms"], "checkpoint_s": run["checkpoint_s"],
            "arl_train_seconds": run["seconds"], "command": run["command"]}
