"""The paper's Tables 1 and 2 from arl-probe run folders (metrics.json + probe.json)."""

from __future__ import annotations

import json
from pathlib import Path

from arl.progress import bar
from arl.report.table import Column, Row

# the paper's row names and order
PRETRAINING = {"none": "No pre-training", "imagenet": "ImageNet", "stdim": "Contrastive (ST-DIM)",
               "forward": "Forward", "inverse": "Inverse", "bc": "Behaviour Cloning"}
ORDER = list(PRETRAINING)
SHORT = {"pedestrian_hazard": "hp", "vehicle_hazard": "hv", "red_light": "hr"}


def find_runs(folders) -> list[Path]:
    runs = []
    for folder in folders:
        folder = Path(folder)
        if (folder / "metrics.json").exists() and (folder / "probe.json").exists():
            runs.append(folder)
        else:
            runs += sorted(p.parent for p in folder.rglob("probe.json") if (p.parent / "metrics.json").exists())
    return list(dict.fromkeys(runs))  # the order given, each run once


def row_label(label: str) -> str:
    """``forward random`` -> ``Forward Random``, ``bc end_to_end`` -> ``Behaviour Cloning
    End to end``; a label that does not start with a pre-training objective is kept."""
    base, _, rest = label.partition(" ")
    if base not in PRETRAINING:
        return label
    rest = rest.replace("_", " ")
    return f"{PRETRAINING[base]} {rest[:1].upper()}{rest[1:]}".strip()


def paper_order(labels) -> list[str]:
    """The paper's row order (no pre-training first, BC last), then the other labels;
    labels of the same rank stay in the order given (an experiment's config order)."""
    def rank(label):
        base = label.split(" ")[0]
        return ORDER.index(base) if base in ORDER else len(ORDER)

    return sorted(labels, key=rank)  # sorted() is stable: equal ranks keep the order given


def probe_table(folders, progress: bool | None = False) -> tuple[list[Row], list[Column]]:
    runs = find_runs(folders)
    if not runs:
        raise FileNotFoundError(f"no arl-probe runs (metrics.json + probe.json) under {', '.join(map(str, folders))}")
    groups: dict[str, list[dict]] = {}
    columns: dict[str, Column] = {}
    for run in bar(runs, desc="probe runs", unit="run", enabled=progress):
        metrics = json.loads((run / "metrics.json").read_text())
        label = json.loads((run / "probe.json").read_text())["label"]
        flat = {}
        for name, m in metrics.items():
            if "f1" in m:
                key = f"{name}.f1"
                columns.setdefault(key, Column(key, SHORT.get(name, name), "F1", True, 100.0, 0))
                flat[key] = m["f1"]
            if "mae_deg" in m:
                for part in ("left", "straight", "right"):
                    key = f"{name}.{part}"
                    columns.setdefault(key, Column(key, part, "MAE°", False, 1.0, 2))
                    flat[key] = m["mae_deg"].get(part)
        groups.setdefault(label, []).append(flat)
    cols = sorted(columns.values(), key=lambda c: (c.group != "F1", list(columns).index(c.key)))
    rows = []
    for label in paper_order(groups):
        row = Row(row_label(label))
        for col in cols:
            row.values[col.key] = [flat.get(col.key) for flat in groups[label]]
        rows.append(row)
    return rows, cols
