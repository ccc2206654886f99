"""How long an experiment's stages will take, for its progress bar and ``status=true``.

A stage's size is read from its own command (the frames a preset collects, steps x
batch x objectives of a pre-training sweep, probe steps x seeds, episodes a driving
sweep drives), so that no stage function has to report it. The seconds per unit of
each kind of stage come from what has run: the same stage in this experiment's or a
sibling experiment's ``summary.json`` (same scale) gives its time outright; otherwise
the rate of the stages of its kind that ran; before any has run, rough rates measured
at mini scale on 2 CPU cores, which the first finished stage of each kind replaces.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from omegaconf import OmegaConf

from arl.config import conf_dir
from arl.sim.scene import WEATHER_SETS

# seconds per unit at mini scale on 2 CPU cores (README's timings), and per stage
DEFAULT_RATE = {"collect": 0.01, "subset": 0.0005, "pretrain": 0.002, "probe linear": 0.003,
                "probe finetune": 0.15, "drive": 6.0, "report": 0.0}
STARTUP_S = 10.0  # a stage command's own start: interpreter, imports, Hydra


@dataclass(frozen=True)
class Size:
    kind: str     # collect, subset, pretrain, probe linear, probe finetune, drive, report
    units: float  # frames, images, steps or episodes; 1 for a report


def _args(cmd: list[str]) -> dict[str, str]:
    return dict(a.split("=", 1) for a in cmd if "=" in a and not a.startswith("-"))


def _count(value: str) -> int:
    return len(value.split(","))


def preset_frames(name: str) -> float | None:
    """Frames a dataset preset of conf/dataset/ collects at most (its ``defaults`` followed)."""
    def load(preset: str):
        path = Path(conf_dir()) / "dataset" / f"{preset}.yaml"
        if not path.exists():
            return None
        cfg = OmegaConf.load(path)
        merged = OmegaConf.create()
        for base in cfg.pop("defaults", []):
            if isinstance(base, str) and base != "_self_":
                merged = OmegaConf.merge(merged, load(base) or {})
        return OmegaConf.merge(merged, cfg)

    cfg = load(name)
    if cfg is None or "episodes" not in cfg or "frames_per_episode" not in cfg:
        return None
    return float(cfg.episodes * cfg.frames_per_episode)


def stage_size(stage: str, cmd: list[str]) -> Size:
    """The kind and size of a stage from its name and command line."""
    kind, args = stage.split(" ")[0], _args(cmd)
    if kind == "collect":
        return Size(kind, preset_frames(args.get("dataset", "")) or 0.0)
    if kind == "subset":  # reads the whole source folder, which is named after its preset
        return Size(kind, preset_frames(Path(cmd[3]).name) or 0.0)
    if kind == "pretrain":
        return Size(kind, float(args.get("trainer.max_steps", 0)) * float(args.get("data.batch_size", 0))
                    * _count(args.get("objective", "")) * _count(args.get("seed", "0")))
    if kind == "probe":
        return Size(f"probe {args.get('mode', 'linear')}", float(args.get("steps", 0)) * _count(args.get("seed", "0")))
    if kind == "drive":
        weathers = 1 if args.get("weathers_per_route") == "one" else len(WEATHER_SETS.get(args.get("weather", ""),
                                                                                              ("one",)))
        return Size(kind, float(args.get("routes", 25)) * _count(args.get("traffic", "")) * weathers
                    * float(args.get("repetitions", 1)))
    return Size(kind, 1.0)


def stage_records(out: Path, scale: str) -> list[dict]:
    """``{stage, kind, units, seconds}`` of every stage timed in ``out``'s summary.json and
    in those of its sibling experiment folders at the same scale (this folder's first)."""
    paths = [out / "summary.json"]
    if out.parent.is_dir():
        paths += sorted(p for p in out.parent.glob("*/summary.json") if p.parent != out)
    records = []
    for path in paths:
        try:
            summary = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if summary.get("scale") != scale:
            continue
        sizes = summary.get("stage_sizes", {})
        for stage, seconds in summary.get("stage_seconds", {}).items():
            size = sizes.get(stage, {})
            records.append({"stage": stage, "kind": size.get("kind", stage.split(" ")[0]),
                            "units": size.get("units"), "seconds": float(seconds)})
    return records


class Estimates:
    """Seconds a stage will take, from the records of what ran and the default rates."""

    def __init__(self, records: list[dict]):
        self.records = list(records)

    def add(self, stage: str, size: Size, seconds: float) -> None:
        self.records.insert(0, {"stage": stage, "kind": size.kind, "units": size.units, "seconds": seconds})

    def seconds(self, stage: str, size: Size) -> float:
        for r in self.records:
            if r["stage"] == stage and r["units"] in (None, size.units):
                return r["seconds"]
        same = [r for r in self.records if r["kind"] == size.kind and r["units"]]
        if same and size.units:
            work = sum(max(0.0, r["seconds"] - STARTUP_S) for r in same)
            return STARTUP_S + size.units * work / sum(r["units"] for r in same)
        return STARTUP_S + size.units * DEFAULT_RATE.get(size.kind, 0.0)


def duration(seconds: float) -> str:
    """``42 s``, ``3 min 05 s``, ``2 h 07 min``: a time as a person reads it."""
    seconds = max(0, round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    minutes, s = divmod(seconds, 60)
    if minutes < 60:
        return f"{minutes} min {s:02d} s"
    hours, m = divmod(minutes, 60)
    return f"{hours} h {m:02d} min"
