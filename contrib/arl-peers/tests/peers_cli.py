"""Running arl's console scripts as a user would, in a fresh process."""

from __future__ import annotations

import csv
import subprocess
from pathlib import Path

DEBUG = ["debug=default", "encoder=tiny", "data.batch_size=8"]


def run(*args: str, check: bool = True, env: dict | None = None) -> subprocess.CompletedProcess:
    proc = subprocess.run(list(args), capture_output=True, text=True, timeout=600, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n"
                             f"{proc.stderr[-5000:]}")
    return proc


def train(out: Path, data: Path, *overrides: str, check: bool = True) -> subprocess.CompletedProcess:
    return run("arl-train", f"data.train={data}", f"out_dir={out}", *DEBUG, *overrides, check=check)


def logged(run_dir: Path, key: str) -> list[float]:
    """Every value of ``key`` in the run's CSV logs."""
    values = []
    for path in sorted((run_dir / "logs").glob("version_*/metrics.csv")):
        with open(path) as fh:
            values += [float(r[key]) for r in csv.DictReader(fh) if r.get(key)]
    return values
