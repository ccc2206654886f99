"""Pre-training loss curves of arl-train run folders: one panel per objective, one line
per seed, and how flat each curve ends (has the schedule run long enough?).

The plateau measure compares the mean training loss of the last 10 % of the steps with
that of the 10 % before them: ``drop`` is their relative difference, so a curve that has
stopped falling has ``drop`` near 0 (the ``PLATEAU`` bound says where "near" ends).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import yaml

PLATEAU = 0.03  # a drop below 3 % over the last tenth of the schedule counts as a plateau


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


def plateau_drop(curve: list[tuple[int, float]]) -> float | None:
    if len(curve) < 20:
        return None
    n = max(2, len(curve) // 10)
    last = sum(v for _, v in curve[-n:]) / n
    before = sum(v for _, v in curve[-2 * n:-n]) / n
    return (before - last) / abs(before) if before else None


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
        drop = plateau_drop(curve)
        rows.append({**describe(run), "run": str(run), "steps": curve[-1][0], "final_loss": curve[-1][1],
                     "drop_last_tenth": drop, "plateau": drop is not None and drop < PLATEAU, "curve": curve})
    if not rows:
        raise FileNotFoundError(f"no arl-train runs with a logged train/loss under {', '.join(map(str, folders))}")
    return rows


def to_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["objective", "seed", "dataset", "steps", "final_loss", "drop_last_tenth", "plateau", "run"])
    for r in rows:
        drop = "" if r["drop_last_tenth"] is None else f"{r['drop_last_tenth']:.4f}"
        w.writerow([r["objective"], r["seed"], r["dataset"], r["steps"], f"{r['final_loss']:.5f}", drop,
                    r["plateau"], r["run"]])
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
            for v in loss:  # an exponential moving average, as the logs are noisy per batch
                ema = 0.9 * ema + 0.1 * v
                smooth.append(ema)
            flat = "plateau" if r["plateau"] else "still falling"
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
