"""A results table: rows of mean ± std per column, the best bold, near-best underlined.

Shared by the probe tables (the paper's Tables 1 and 2) and the driving tables (3 and
4): each column knows whether higher is better, how to scale and how many decimals.
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from dataclasses import dataclass, field
from typing import Callable


@dataclass(frozen=True)
class Column:
    """One column: an affordance plugin declares its own (arl.probe.affordance), keyed
    by the metric's dotted path in its metrics dict."""

    key: str                 # how a run's value is found (see the builders)
    title: str
    group: str = ""
    higher_is_better: bool = True
    scale: float = 1.0
    decimals: int = 0


def metric_values(metrics: dict, prefix: str = "") -> dict[str, object]:
    """The leaves of a metrics dict (metrics.json's, per affordance) by dotted path
    (``mae_deg.left``): what a Column's key names."""
    out: dict[str, object] = {}
    for key, value in metrics.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(metric_values(value, f"{path}."))
        else:
            out[path] = value
    return out


@dataclass
class Row:
    label: str
    values: dict[str, list[float]] = field(default_factory=dict)  # column key -> one value per run

    def mean_std(self, key: str) -> tuple[float, float] | None:
        vals = [v for v in self.values.get(key, []) if v is not None and not math.isnan(v)]
        if not vals:
            return None
        return statistics.fmean(vals), (statistics.stdev(vals) if len(vals) > 1 else 0.0)

    @property
    def runs(self) -> int:
        return max((len(v) for v in self.values.values()), default=0)


def marks(rows: list[Row], columns: list[Column]) -> dict[tuple[str, str], str]:
    """(row, column) -> 'best' or 'near': best mean bold; within one std of it underlined.

    "Within one std" uses the best row's standard deviation: a row is underlined when
    its mean lies no further from the best mean than the best's own spread.
    """
    out = {}
    for col in columns:
        stats = [(r.label, r.mean_std(col.key)) for r in rows]
        stats = [(label, ms) for label, ms in stats if ms is not None]
        if len(stats) < 2:
            continue
        pick = max if col.higher_is_better else min
        best_label, (best, best_std) = pick(stats, key=lambda t: t[1][0])
        for label, (mean, _) in stats:
            if math.isclose(mean, best, rel_tol=1e-12, abs_tol=1e-12):
                out[(label, col.key)] = "best"
            elif abs(mean - best) <= best_std:
                out[(label, col.key)] = "near"
    return out


def _cell(row: Row, col: Column) -> tuple[str, str] | None:
    ms = row.mean_std(col.key)
    if ms is None:
        return None
    mean, std = ms
    return f"{mean * col.scale:.{col.decimals}f}", f"{std * col.scale:.{col.decimals}f}"


def _rendered(rows: list[Row], columns: list[Column], cell: Callable, best: Callable, near: Callable,
              missing: str) -> list[list[str]]:
    """Per row, its formatted cells: ``cell(mean, std)`` wrapped by ``best``/``near``."""
    mk = marks(rows, columns)
    out = []
    for row in rows:
        cells = []
        for col in columns:
            ms = _cell(row, col)
            if ms is None:
                cells.append(missing)
                continue
            text = cell(*ms)
            mark = mk.get((row.label, col.key))
            cells.append(best(text) if mark == "best" else near(text) if mark == "near" else text)
        out.append(cells)
    return out


def _header(col: Column) -> str:
    arrow = "↑" if col.higher_is_better else "↓"
    return f"{col.group} {col.title} {arrow}".strip()


def to_markdown(rows: list[Row], columns: list[Column], title: str = "") -> str:
    lines = [f"**{title}**", ""] if title else []
    lines += ["| " + " | ".join(["pre-training", *[_header(c) for c in columns], "runs"]) + " |",
              "|" + "---|" * (len(columns) + 2)]
    cells = _rendered(rows, columns, lambda m, s: f"{m} ± {s}", lambda t: f"**{t}**", lambda t: f"<u>{t}</u>", "–")
    lines += ["| " + " | ".join([row.label, *c, str(row.runs)]) + " |" for row, c in zip(rows, cells)]
    return "\n".join(lines) + "\n"


def _latex(text: str) -> str:
    for plain, tex in (("↑", "$\\uparrow$"), ("↓", "$\\downarrow$"), ("°", "$^\\circ$"), ("%", "\\%")):
        text = text.replace(plain, tex)
    return text


def to_latex(rows: list[Row], columns: list[Column], caption: str = "") -> str:
    out = [f"% {caption}"] if caption else []
    out += ["\\begin{tabular}{l" + "c" * len(columns) + "}", "\\toprule",
            " & ".join(["Pre-training", *[_latex(_header(c)) for c in columns]]) + " \\\\", "\\midrule"]
    cells = _rendered(rows, columns, lambda m, s: f"${m}\\pm{s}$", lambda t: f"\\textbf{{{t}}}",
                      lambda t: f"\\underline{{{t}}}", "--")
    out += [" & ".join([row.label, *c]) + " \\\\" for row, c in zip(rows, cells)]
    out += ["\\bottomrule", "\\end{tabular}"]
    return "\n".join(out) + "\n"


def to_csv(rows: list[Row], columns: list[Column]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["row", "runs", *[f"{c.group} {c.title} {s}".strip() for c in columns for s in ("mean", "std")]])
    for row in rows:
        vals = []
        for col in columns:
            ms = row.mean_std(col.key)
            vals += ["", ""] if ms is None else [f"{ms[0] * col.scale:.6g}", f"{ms[1] * col.scale:.6g}"]
        w.writerow([row.label, row.runs, *vals])
    return buf.getvalue()
