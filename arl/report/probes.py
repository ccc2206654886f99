"""The paper's Tables 1 and 2 from arl-probe run folders (metrics.json + probe.json)."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

from arl.progress import bar
from arl.report.table import Column, Row, metric_values

# the paper's row names and order
PRETRAINING = {"none": "No pre-training", "imagenet": "ImageNet", "stdim": "Contrastive (ST-DIM)",
               "forward": "Forward", "inverse": "Inverse", "bc": "Behaviour Cloning"}
ORDER = list(PRETRAINING)
# a probe's ``inputs`` in its row name
INPUTS_SUFFIX = {"joint": "", "image": " (image only)", "no_speed": " (no speed)",
                 "classes_on_image": " (class heads on the image)"}


def labels_name(labels: str) -> str:
    """A labelled set's name in tables and findings: ``half_hour`` reads "half hour labels"."""
    return f"{labels.replace('_', ' ')} labels"


def labelled_row(labels: str, row: str) -> str:
    """A row's name in a table with several labelled sets: "half hour labels, 20 h data"."""
    return f"{labels_name(labels)}, {row}"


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
    End to end``; an outside objective's label reads as its ``title`` (``aco`` -> ``ACO``)
    where it declares one; any other label is kept."""
    base, _, rest = label.partition(" ")
    title = PRETRAINING.get(base) or _plugin_title(base)
    if title is None:
        return label
    rest = rest.replace("_", " ")
    return f"{title} {rest[:1].upper()}{rest[1:]}".strip()


def _plugin_title(name: str) -> str | None:
    from arl.registry import PluginError, registry

    objectives = registry("objectives")
    if name not in objectives:
        return None
    try:
        return getattr(objectives.get(name), "title", None)
    except PluginError:  # a broken plugin keeps its label; arl plugins --check names it
        return None


def paper_order(labels) -> list[str]:
    """The paper's row order (no pre-training first, BC last), then the other labels;
    labels of the same rank stay in the order given (an experiment's config order)."""
    def rank(label):
        base = label.split(" ")[0]
        return ORDER.index(base) if base in ORDER else len(ORDER)

    return sorted(labels, key=rank)  # sorted() is stable: equal ranks keep the order given


def run_columns(run: Path, metrics: dict, about: dict) -> list[Column]:
    """The columns of one probe run: those its probe.json keeps (each affordance plugin
    declares its own), or, for a run written without them, the installed plugins'."""
    if "columns" in about:
        return [Column(**c) for c in about["columns"]]
    from arl.registry import PluginError, registry

    out = []
    for name in metrics:
        try:
            affordance = registry("affordances").get(name)
        except PluginError:
            raise FileNotFoundError(f"{run / 'probe.json'}: names no report columns and affordance '{name}' "
                                    f"is not installed to say them") from None
        out += [Column(**{**asdict(c), "key": f"{name}.{c.key}"}) for c in affordance.columns()]
    return out


def probe_table(folders, progress: bool | None = False) -> tuple[list[Row], list[Column]]:
    """Rows of mean ± std over seeds; a column per number each affordance measures, in
    the order its plugin declares them, grouped (F1 columns together, say) in the order
    the groups first appear."""
    runs = find_runs(folders)
    if not runs:
        raise FileNotFoundError(f"no arl-probe runs (metrics.json + probe.json) under {', '.join(map(str, folders))}")
    groups: dict[tuple[str, str], list[dict]] = {}
    columns: dict[str, Column] = {}
    for run in bar(runs, desc="probe runs", unit="run", enabled=progress):
        metrics = json.loads((run / "metrics.json").read_text())
        about = json.loads((run / "probe.json").read_text())
        label, inputs = about["label"], about.get("inputs", "joint")
        for col in run_columns(run, metrics, about):
            columns.setdefault(col.key, col)
        flat = {f"{name}.{path}": v for name, m in metrics.items() for path, v in metric_values(m).items()}
        groups.setdefault((label, inputs), []).append(flat)
    order = list(dict.fromkeys(c.group for c in columns.values()))
    cols = sorted(columns.values(), key=lambda c: (order.index(c.group), list(columns).index(c.key)))
    rows = []
    # an encoder's image-only probes right below its joint ones
    kinds = [*INPUTS_SUFFIX, *sorted({inputs for _, inputs in groups} - INPUTS_SUFFIX.keys())]
    for label in paper_order(dict.fromkeys(label for label, _ in groups)):
        for inputs in kinds:
            if (label, inputs) not in groups:
                continue
            row = Row(row_label(label) + INPUTS_SUFFIX.get(inputs, f" ({inputs})"))
            for col in cols:
                row.values[col.key] = [flat.get(col.key) for flat in groups[label, inputs]]
            rows.append(row)
    return rows, cols
