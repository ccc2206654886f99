"""Copy what an experiment's tables, findings and loss curves are made from into a folder
to commit (docs/results/runs/<name>_<scale>), and nothing else.

An experiment folder holds model weights, checkpoints and predictions (hundreds of MB at
cpu scale) beside the few files the committed pages read: the drives' results.json and
episodes.csv, the probes' metrics.json and probe.json, the loss logs, and the configs that
say what ran. This copies those, the pre-training runs the probes were fine-tuned from
(their config and loss log, under pretrain/<objective>/seed<k>/, as the loss curves read
them), and the experiment's own config.yaml, summary.json and commands.log; run it where
arl-experiment ran, whose paths are relative to there:

    python tools/keep_runs.py runs/experiments/table3_driving_cpu docs/results/runs/table3_driving_cpu

It refuses a destination that holds files already (``--replace`` empties it first), so a
committed folder is never mixed with a new run's files.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import yaml

TOP = ("config.yaml", "summary.json", "commands.log")
#: per stage folder, the files the pages read and the config that made them
KEPT = {"drive": ("results.json", "episodes.csv", "config.yaml"),
        "probe": ("probe.json", "metrics.json", "config.yaml", "metrics.csv")}


def kept_files(experiment: Path) -> dict[Path, Path]:
    """Destination (relative) -> source of every file to keep from ``experiment``."""
    if not (experiment / "config.yaml").is_file():
        raise FileNotFoundError(f"{experiment}: no config.yaml, not an arl-experiment folder")
    out = {Path(name): experiment / name for name in TOP if (experiment / name).is_file()}
    for stage, names in KEPT.items():
        for path in sorted((experiment / stage).rglob("*")):
            if path.is_file() and path.name in names and ".hydra" not in path.parts:
                out[path.relative_to(experiment)] = path
    for config in sorted((experiment / "probe").rglob("config.yaml")):
        ckpt = (yaml.safe_load(config.read_text()) or {}).get("encoder_ckpt")
        if not ckpt:
            continue
        run = Path(ckpt).parent  # relative to where arl-experiment ran, as this is run
        if not run.is_dir():
            raise FileNotFoundError(f"{config}: its encoder_ckpt's run {run} is not here (run this where "
                                    f"arl-experiment ran)")
        where = Path("pretrain") / run.parent.name / run.name  # pretrain/<objective>/seed<k>
        for path in [run / "config.yaml", *sorted(run.glob("logs/*/metrics.csv"))]:
            if path.is_file():
                out[where / path.relative_to(run)] = path
    return out


def keep(experiment: Path, dest: Path, replace: bool = False) -> int:
    """Copy the kept files of ``experiment`` into ``dest``; the count copied."""
    files = kept_files(experiment)
    if dest.exists() and any(dest.iterdir()):
        if not replace:
            raise FileExistsError(f"{dest}: holds files already; --replace empties it first")
        shutil.rmtree(dest)
    for rel, src in files.items():
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dest / rel)
    return len(files)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("experiment", type=Path, help="an arl-experiment folder (runs/experiments/NAME_SCALE)")
    ap.add_argument("dest", type=Path, help="the folder to commit (docs/results/runs/NAME_SCALE)")
    ap.add_argument("--replace", action="store_true", help="empty dest first")
    args = ap.parse_args(argv)
    try:
        n = keep(args.experiment, args.dest, args.replace)
    except (FileNotFoundError, FileExistsError) as exc:
        sys.exit(f"error: {exc}")
    print(f"{n} files from {args.experiment} in {args.dest}")


if __name__ == "__main__":
    main()
