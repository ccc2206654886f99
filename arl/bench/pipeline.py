"""``arl bench pipeline``: the whole pipeline at a scale's settings, on small data, stage by stage.

A smoke run of what ``arl-experiment recipe=... scale=paper`` runs: the scale's encoder,
trainer, batch size, cameras and loader workers, the ``paper_*`` dataset presets, but
a few dozen episodes, a few hundred steps and 2 routes. Each command's time and result
is a JSON line. It shows that the path works on a machine and how long each stage
takes to get going, not the paper's numbers (a few hundred steps learn little).
Stages find what earlier ones wrote in ``work``: ``--stages collect`` first, other
measurements on the collected set, then ``--stages train probe drive``.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import sys
from pathlib import Path

from omegaconf import OmegaConf

from arl.bench.commands import CommandFailed, run_logged
from arl.config import ConfigError, conf_dir

STAGES = ("collect", "train", "probe", "drive")


def scale_config(name: str):
    path = Path(conf_dir()) / "scale" / f"{name}.yaml"
    if not path.exists():
        scales = sorted(p.stem for p in path.parent.glob("*.yaml"))
        raise ConfigError(f"--scale: no scale '{name}'; scales: {', '.join(scales)}")
    return OmegaConf.load(path)


class Smoke:
    """The folders and commands of one smoke run in ``work``."""

    def __init__(self, work: str | Path, scale: str, trainer: str | None, encoder: str | None,
                 batch_size: int | None, loader_workers: int | str | None):
        self.work, self.s = Path(work), scale_config(scale)
        self.trainer = trainer or self.s.trainer
        self.encoder = encoder or self.s.encoder
        self.batch_size = batch_size or self.s.batch_size
        self.probe_batch_size = batch_size or self.s.probe_batch_size
        self.loader_workers = loader_workers if loader_workers is not None else self.s.loader_workers
        prefix = self.s.prefix
        self.train_data = self.work / "data" / f"{prefix}t1_50h"
        self.test_data = self.work / "data" / f"{prefix}t2_test_1h"
        self.labelled = self.work / "data" / f"{prefix}t1_50h_labelled"
        self.runs = self.work / "runs"

    def run(self, stage: str, step: str, args: list[str], fresh: Path | None = None, **result) -> dict:
        """One command; ``fresh``: its output folder, emptied first (a rerun times the
        stage again instead of finding its outputs)."""
        if fresh is not None and fresh.exists():
            shutil.rmtree(fresh)
        print(f"pipeline: {stage} {step} ...", file=sys.stderr, flush=True)
        row = {"name": "pipeline", "stage": stage, "step": step, "command": shlex.join(args)}
        try:
            row["seconds"] = run_logged(args, self.work / "logs" / f"{stage}_{step}.log")
        except CommandFailed as exc:
            print(f"pipeline: {stage} {step}: {exc}", file=sys.stderr, flush=True)
            return {**row, "ok": False, "error": str(exc)}
        print(f"pipeline: {stage} {step}: {row['seconds']:.1f} s", file=sys.stderr, flush=True)
        return {**row, "ok": True, **result}


def _collect(smoke: Smoke, episodes: int, frames: int, test_episodes: int, test_frames: int, workers: int):
    prefix = smoke.s.prefix
    for preset, out, eps, n in ((f"{prefix}t1_50h", smoke.train_data, episodes, frames),
                                (f"{prefix}t2_test_1h", smoke.test_data, test_episodes, test_frames)):
        # arl-collect resumes: a complete set in ``work`` is kept (and its row says so)
        resumed = (out / "manifest.json").exists()
        row = smoke.run("collect", preset, [
            "arl-collect", f"dataset={preset}", f"episodes={eps}", f"frames_per_episode={n}", "episodes_per_shard=1",
            f"workers={workers}", f"out_dir={out}", "progress=false"])
        if row["ok"]:
            m = json.loads((out / "manifest.json").read_text())
            row.update(frames=m["frames"], episodes=m["episodes"], shards=len(m["shards"]), cameras=m["sensors"],
                       frames_per_s=None if resumed else m["frames"] / row["seconds"], resumed=resumed)
        yield row


def _train(smoke: Smoke, steps: int):
    run_dir = smoke.runs / "train_bc"
    s = smoke.s
    row = smoke.run("train", "bc", [
        "arl-train", "objective=bc", f"encoder={smoke.encoder}", f"trainer={smoke.trainer}",
        f"trainer.max_steps={steps}", f"data.batch_size={smoke.batch_size}", f"data.train={smoke.train_data}",
        f"data.num_workers={smoke.loader_workers}", f"data.cameras=[{','.join(s.cameras)}]",
        f"++objective.lr_milestones=[{max(1, steps * 3 // 4)}]", f"out_dir={run_dir}"], fresh=run_dir)
    if row["ok"]:
        row.update(steps=steps, batch_size=smoke.batch_size, encoder=smoke.encoder, trainer=smoke.trainer,
                   images_per_s_with_start=steps * smoke.batch_size / row["seconds"])
    yield row


def _metrics(run_dir: Path) -> dict:
    m = json.loads((run_dir / "metrics.json").read_text())
    return {k: (v.get("f1") if "f1" in v else v.get("mae_deg", {}).get("all")) for k, v in m.items()}


def _probe(smoke: Smoke, labelled_fraction: float, linear_steps: int, finetune_steps: int):
    row = smoke.run("probe", "subset", ["arl", "data", "subset", str(smoke.train_data), "--fraction",
                                        str(labelled_fraction), "--out", str(smoke.labelled), "--seed", "0"],
                    fresh=smoke.labelled)
    yield row
    if not row["ok"]:
        return
    encoder = smoke.runs / "train_bc" / "encoder.pt"
    for mode, steps in (("linear", linear_steps), ("finetune", finetune_steps)):
        run_dir = smoke.runs / f"probe_{mode}"
        row = smoke.run("probe", mode, [
            "arl-probe", f"encoder_ckpt={encoder}", f"mode={mode}", f"data.train={smoke.labelled}",
            f"data.test={smoke.test_data}", f"steps={steps}", f"batch_size={smoke.probe_batch_size}",
            f"trainer={smoke.trainer}", f"data.num_workers={smoke.loader_workers}", "feature_cache=null",
            f"out_dir={run_dir}", "progress=false"], fresh=run_dir)
        if row["ok"]:
            row.update(steps=steps, metrics=_metrics(run_dir))
        yield row
        if not row["ok"]:
            return


def _drive(smoke: Smoke, routes: int, max_route_m: float, max_steps: int, workers: int):
    run_dir = smoke.runs / "drive"
    row = smoke.run("drive", "finetuned", [
        "arl-drive", "agent=affordances", "affordances=model", f"model_ckpt={smoke.runs / 'probe_finetune'}",
        "town=town02", "traffic=regular", "weather=new", f"routes={routes}", f"max_route_m={max_route_m}",
        f"max_steps={max_steps}", f"workers={workers}", f"out_dir={run_dir}", "progress=false"], fresh=run_dir)
    if row["ok"]:
        r = json.loads((run_dir / "results.json").read_text())
        row.update({k: r[k] for k in ("episodes", "success_rate", "route_completion", "timeouts", "collisions")},
                   episode_wall_s=r.get("episode_wall_s"))
    yield row


def run(work: str, scale: str = "paper", stages=STAGES, episodes: int = 64, frames: int = 250,
        test_episodes: int = 8, test_frames: int = 150, collect_workers: int | None = None, steps: int = 300,
        linear_steps: int = 2000, finetune_steps: int = 200, labelled_fraction: float = 0.25, routes: int = 2,
        max_route_m: float = 150.0, max_steps: int = 600, drive_workers: int = 2, trainer: str | None = None,
        encoder: str | None = None, batch_size: int | None = None, loader_workers=None):
    """Yields one row per command; a failed command's row has ``ok: false`` and ends the run."""
    unknown = [s for s in stages if s not in STAGES]
    if unknown:
        raise ConfigError(f"--stages: unknown stage '{unknown[0]}'; stages: {', '.join(STAGES)}")
    smoke = Smoke(work, scale, trainer, encoder, batch_size, loader_workers)
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    parts = {"collect": lambda: _collect(smoke, episodes, frames, test_episodes, test_frames,
                                         collect_workers or max(1, cpus - 2)),
             "train": lambda: _train(smoke, steps),
             "probe": lambda: _probe(smoke, labelled_fraction, linear_steps, finetune_steps),
             "drive": lambda: _drive(smoke, routes, max_route_m, max_steps, drive_workers)}
    for stage in STAGES:
        if stage not in stages:
            continue
        for row in parts[stage]():
            yield {**row, "scale": scale}
            if not row["ok"]:
                return
