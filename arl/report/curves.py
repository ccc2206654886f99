"""Pre-training loss curves of arl-train run folders: one panel per objective, one line
per seed, and how flat each curve ends (has the schedule run long enough?).

The plateau rule: fit log(loss) against the step by least squares over the last
``PLATEAU_SHARE`` (a fifth) of the logged points; the fall over that stretch is
``-slope * span`` (``span``: the steps it covers; a fall of log(loss), about the relative
fall: 0.02 is 2 %), with the standard error the regression gives it. A curve is on a
plateau when even ``fall + 1 SE`` is below ``PLATEAU_FALL``: a curve too noisy to bound
its fall that tightly is not called flat. With fewer than ``PLATEAU_POINTS`` points in
that stretch the rule cannot tell (None). Each logged point is the mean loss over its
logging interval (arl.objectives.module), not one batch's: single batches are too noisy.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import yaml

PLATEAU_SHARE = 0.2   # the rule looks at the last fifth of the logged points
PLATEAU_FALL = 0.02   # a plateau: the loss falls by less than 2 % over it, one standard error included
PLATEAU_POINTS = 10   # fewer logged points in that fifth: cannot tell


def train_runs(folders) -> list[Path]:
    """arl-train run folders (config.yaml + logs/) in and under ``folders``, in order."""
    runs = []
    for folder in map(Path, folders):
        found = [folder] if (folder / "logs").is_dir() else sorted(p.parent for p in folder.rglob("logs")
                                                                      if (p.parent / "config.yaml").exists())
        runs += [r for r in found if (r / "config.yaml").exists()]
    return list(dict.fromkeys(runs))


def loss_curve(run: Path) -> list[tuple[int, float]]:
    """(step, train/loss) over every logged version of a run (a resumed run adds one)."""
    points = {}
    for path in sorted(run.glob("logs/version_*/metrics.csv"), key=lambda p: int(p.parent.name.split("_")[1])):
        with open(path, newline="") as fh:
            for row in csv.DictReader(fh):
                if row.get("train/loss") not in (None, ""):
                    points[int(row["step"])] = float(row["train/loss"])
    return sorted(points.items())


def plateau_fall(curve: list[tuple[int, float]]) -> tuple[float, float] | None:
    """(fall, its standard error) of log(loss) over the last fifth of ``curve``, from the
    least-squares line through it (the module docstring's rule); None where the fifth
    holds under ``PLATEAU_POINTS`` points or a loss <= 0."""
    n = int(len(curve) * PLATEAU_SHARE)
    tail = curve[-n:] if n >= PLATEAU_POINTS else []
    if not tail or any(v <= 0 for _, v in tail):
        return None
    x = [float(s) for s, _ in tail]
    y = [math.log(v) for _, v in tail]
    mx, my = sum(x) / len(x), sum(y) / len(y)
    sxx = sum((a - mx) ** 2 for a in x)
    slope = sum((a - mx) * (b - my) for a, b in zip(x, y)) / sxx
    residual = sum((b - my - slope * (a - mx)) ** 2 for a, b in zip(x, y))
    se = math.sqrt(residual / (len(x) - 2) / sxx)
    span = x[-1] - x[0]
    return -slope * span, se * span


def on_plateau(fall: tuple[float, float] | None) -> bool | None:
    """The rule on ``plateau_fall``'s answer: True, False or None (cannot tell)."""
    return None if fall is None else fall[0] + fall[1] < PLATEAU_FALL


def describe(run: Path) -> dict:
    cfg = yaml.safe_load((run / "config.yaml").read_text()) or {}
    return {"objective": (cfg.get("objective") or {}).get("name", "?"), "seed": cfg.get("seed"),
            "dataset": Path(str((cfg.get("data") or {}).get("train", "?"))).name}


def summary(folders) -> list[dict]:
    rows = []
    for run in train_runs(folders):
        curve = loss_curve(run)
        if not curve:
            continue
        fall = plateau_fall(curve)
        rows.append({**describe(run), "run": str(run), "steps": curve[-1][0], "final_loss": curve[-1][1],
                     "fall_last_fifth": None if fall is None else fall[0], "fall_se": None if fall is None else fall[1],
                     "plateau": on_plateau(fall), "curve": curve})
    if not rows:
        raise FileNotFoundError(f"no arl-train runs with a logged train/loss under {', '.join(map(str, folders))}")
    return rows


def to_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["objective", "seed", "dataset", "steps", "final_loss", "fall_last_fifth", "fall_se", "plateau",
                "run"])
    for r in rows:
        fall, se = ("", "") if r["fall_last_fifth"] is None else (f"{r['fall_last_fifth']:.4f}", f"{r['fall_se']:.4f}")
        w.writerow([r["objective"], r["seed"], r["dataset"], r["steps"], f"{r['final_loss']:.5f}", fall, se,
                    "" if r["plateau"] is None else r["plateau"], r["run"]])
    return buf.getvalue()


def panels(rows: list[dict]) -> list[tuple[str, list[dict]]]:
    """One panel per objective and pre-training dataset (Table 2 trains each objective on
    expert and on random data: one panel would mix their seeds), titled by the objective,
    with the dataset where the picture holds more than one or only one panel."""
    keys = list(dict.fromkeys((r["objective"], r["dataset"]) for r in rows))
    named = len(keys) == 1 or len({d for _, d in keys}) > 1
    return [(f"{o} ({d})" if named else o, [r for r in rows if (r["objective"], r["dataset"]) == (o, d)])
            for o, d in keys]


def plot(rows: list[dict], png: Path, title: str = "") -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = panels(rows)
    fig, axes = plt.subplots(1, len(groups), figsize=(3.6 * len(groups), 3.2), squeeze=False,
                             layout="constrained")
    for ax, (name, group) in zip(axes[0], groups):
        for r in group:
            steps, loss = zip(*r["curve"])
            smooth, ema = [], loss[0]
            for v in loss:  # an exponential moving average: even interval means are noisy
                ema = 0.9 * ema + 0.1 * v
                smooth.append(ema)
            flat = {True: "plateau", False: "still falling", None: "too short to tell"}[r["plateau"]]
            ax.plot(steps, smooth, lw=1.2, label=f"seed {r['seed']} ({flat})")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("step")
        ax.set_yscale("log")
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("training loss (EMA)")
    if title:
        fig.suptitle(title, fontsize=11)
    fig.savefig(png, dpi=110)
    plt.close(fig)
