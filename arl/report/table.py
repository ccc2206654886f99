"""A results table: rows of mean ± std per column, the best bold, near-best underlined,
and below it a legend that says what each column is and how to read a cell.

Shared by the probe tables (the paper's Tables 1 and 2) and, for the legend's wording of
cells and scales, the driving tables (3 and 4): each column knows whether higher is
better, how to scale and how many decimals.

The rules (``LEGEND_RULES`` words them in every table):

- a cell is the mean over the row's runs, "± s" their sample std where it has two or more
  runs; over one run it is the value alone;
- bold is the best shown value of a column where one row alone has it: a tie for the best
  (two rows whose rounded values are equal) bolds neither, and the rows that tie are
  underlined, as are the values within one std (the best row's) of the best;
- a column with no information is not marked at all: one row with a value, or every row
  showing the same value;
- "–" is a cell with nothing to score (an F1 over a test set without a positive, an MAE
  over a regime without a frame).
"""

from __future__ import annotations

import csv
import io
import math
import re
import statistics
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

#: the line a table of a smoke-scale run carries (the quick start's ``mini``)
SMOKE_NOTE = ("`mini` is a smoke scale (a few hundred steps on a few thousand frames): it shows the "
              "pipeline runs, and its numbers mean nothing; the cpu-scale results are in arl's "
              "docs/results.md and docs/results/.")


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

    def scored(self, key: str) -> list[float]:
        return [v for v in self.values.get(key, []) if v is not None and not math.isnan(v)]

    def mean_std(self, key: str) -> tuple[float, float] | None:
        vals = self.scored(key)
        if not vals:
            return None
        return statistics.fmean(vals), (statistics.stdev(vals) if len(vals) > 1 else 0.0)

    @property
    def runs(self) -> int:
        return max((len(v) for v in self.values.values()), default=0)


def shown(value: float, col: Column) -> str:
    """A mean as the table prints it (scaled, rounded)."""
    return f"{value * col.scale:.{col.decimals}f}"


def column_marks(stats: list[tuple[str, float, float]], higher_is_better: bool,
                 show: Callable[[float], str]) -> dict[str, str]:
    """label -> 'best' or 'near' over one column's ``(label, mean, std)``: the rules of
    the module's docstring (one row alone at the best shown value is bold; a tie bolds
    none; ties and values within the best row's std are underlined; a column of one row
    or of one shown value has no marks)."""
    if len(stats) < 2:
        return {}
    values = {label: float(show(mean)) for label, mean, _ in stats}
    if len(set(values.values())) == 1:
        return {}
    pick = max if higher_is_better else min
    top = pick(values.values())
    tied = [label for label, v in values.items() if v == top]
    _, best, best_std = pick(stats, key=lambda t: t[1])
    out = {}
    for label, mean, _ in stats:
        if label in tied:
            out[label] = "best" if len(tied) == 1 else "near"
        elif abs(mean - best) <= best_std:
            out[label] = "near"
    return out


def marks(rows: list[Row], columns: list[Column]) -> dict[tuple[str, str], str]:
    """(row, column) -> 'best' or 'near' (``column_marks``): the best mean bold where one
    row alone shows it; ties and means within one std of it underlined.

    "Within one std" uses the best row's standard deviation: a row is underlined when
    its mean lies no further from the best mean than the best's own spread.
    """
    out = {}
    for col in columns:
        stats = [(r.label, *ms) for r in rows if (ms := r.mean_std(col.key)) is not None]
        for label, mark in column_marks(stats, col.higher_is_better, lambda m, c=col: shown(m, c)).items():
            out[(label, col.key)] = mark
    return out


def _cell(row: Row, col: Column) -> tuple[str, str | None, int] | None:
    """(mean, std or None over one run, runs) as shown."""
    ms = row.mean_std(col.key)
    if ms is None:
        return None
    mean, std = ms
    n = len(row.scored(col.key))
    return shown(mean, col), (f"{std * col.scale:.{col.decimals}f}" if n > 1 else None), n


def _rendered(rows: list[Row], columns: list[Column], cell: Callable, best: Callable, near: Callable,
              missing: str) -> list[list[str]]:
    """Per row, its formatted cells: ``cell(mean, std, n, runs)`` wrapped by ``best``/``near``."""
    mk = marks(rows, columns)
    out = []
    for row in rows:
        cells = []
        for col in columns:
            ms = _cell(row, col)
            if ms is None:
                cells.append(missing)
                continue
            text = cell(*ms, row.runs)
            mark = mk.get((row.label, col.key))
            cells.append(best(text) if mark == "best" else near(text) if mark == "near" else text)
        out.append(cells)
    return out


def _md_cell(mean: str, std: str | None, n: int, runs: int) -> str:
    text = mean if std is None else f"{mean} ± {std}"
    return text if n == runs else f"{text} (n={n})"


def _tex_cell(mean: str, std: str | None, n: int, runs: int) -> str:
    text = f"${mean}$" if std is None else f"${mean}\\pm{std}$"
    return text if n == runs else f"{text} ($n={n}$)"


def _header(col: Column) -> str:
    arrow = "↑" if col.higher_is_better else "↓"
    return f"{col.group} {col.title} {arrow}".strip()


# -- the legend ----------------------------------------------------------------------------

#: what a column group measures, where arl's own affordances declare it
GROUP_WORDS = {"F1": "F1 (%) of the positives", "MAE°": "mean absolute error in degrees",
               "Acc.": "accuracy (%)", "macro F1": "F1 (%) averaged over the classes"}
#: an affordance's name in the legend, where its key's words are not enough
AFFORDANCE_WORDS = {"relative_angle": "ψ (the angle to the route point ahead)"}
REGIMES = ("left", "straight", "right", "all")
#: why a metric can have no value
MISSING_WHY = {"f1": "the test set has no positive frame", "mae_deg": "the test set has no frame of that regime",
               "mae": "the test set has no frame to score"}


def _why(col: Column) -> str:
    metric = col.key.split(".")[1] if "." in col.key else col.key
    return MISSING_WHY.get(metric, "no frame to score")


def _affordance(col: Column) -> str:
    name = col.key.split(".")[0]
    return AFFORDANCE_WORDS.get(name, name.replace("_", " "))


def _runs_words(counts: list[int]) -> str:
    lo, hi = min(counts), max(counts)
    return f"{lo} each" if lo == hi else f"{lo} to {hi}"


def columns_words(columns: list[Column]) -> str:
    """Each column group: what it measures, of which affordances, ↑/↓."""
    parts = []
    for group in dict.fromkeys(c.group for c in columns):
        cols = [c for c in columns if c.group == group]
        arrow = "↑ higher is better" if cols[0].higher_is_better else "↓ lower is better"
        what = GROUP_WORDS.get(group) or (f"mean absolute error in {group[4:]}" if group.startswith("MAE ")
                                          else group or "value")
        by_affordance = list(dict.fromkeys(_affordance(c) for c in cols))
        if len(by_affordance) == 1 and len(cols) > 1:
            ends = [c.title.split(" ")[-1] for c in cols]
            if set(ends) <= set(REGIMES):
                over = f"per regime of the true value ({', '.join(e for e in ends if e != 'all')})"
                over += " and over all frames" if "all" in ends else ""
            else:
                over = f"per {' / '.join(c.title for c in cols)}"
            parts.append(f"{group} {' / '.join(c.title for c in cols)}: {what} of {by_affordance[0]} "
                         f"{over}, {arrow}")
        else:
            names = [_affordance(c) for c in cols]
            named = ", ".join(names[:-1]) + f" and {names[-1]}" if len(names) > 1 else names[0]
            parts.append(f"{group} {' / '.join(c.title for c in cols)}: {what} of {named}, {arrow}")
    return "; ".join(parts)


def legend(rows: list[Row], columns: list[Column]) -> str:
    """One line under a probe table: its columns, how to read a cell, its marks, its "–"."""
    runs = [r.runs for r in rows] or [0]
    text = [f"Legend: {columns_words(columns)}.",
            f"A cell is the mean over its row's runs (`runs`: {_runs_words(runs)}), \"± s\" their sample "
            "std where there are two or more; one run shows its value alone"]
    short = any(0 < len(r.scored(c.key)) < r.runs for r in rows for c in columns)
    text[-1] += " ((n=k): a cell over k of its row's runs)." if short else "."
    text.append("Bold: the best of a column where one row alone has it; underlined: a tie for the best, or "
                "within one std (the best row's) of it; no mark in a column whose values are all the same.")
    missing = [c for c in columns if any(r.mean_std(c.key) is None for r in rows)]
    if missing:
        why = "; ".join(f"{_header(c)[:-2]}: {_why(c)}" for c in missing)
        text.append(f"–: nothing to score ({why}).")
    return " ".join(text)


def smoke_scale(texts) -> bool:
    """Whether these paths (run folders, their data sets and checkpoints) are of the
    ``mini`` scale: a ``mini_*`` data set or a ``*_mini`` experiment."""
    return any(re.match(r"mini_|.*_mini$", part) for t in texts if t for part in Path(str(t)).parts)


def _latex(text: str) -> str:
    for plain, tex in (("↑", "$\\uparrow$"), ("↓", "$\\downarrow$"), ("°", "$^\\circ$"), ("%", "\\%")):
        text = text.replace(plain, tex)
    return text


def latex_text(text: str) -> str:
    """A legend's words in LaTeX."""
    text = text.replace("\\", "\\textbackslash{}")
    for plain, tex in (("&", "\\&"), ("#", "\\#"), ("_", "\\_"), ("`", ""), ("ψ", "$\\psi$"),
                       ("±", "$\\pm$"), ("–", "--"), ("\"", "''")):
        text = text.replace(plain, tex)
    return _latex(text)


def to_markdown(rows: list[Row], columns: list[Column], title: str = "", note: str = "") -> str:
    lines = [f"**{title}**", ""] if title else []
    lines += ["| " + " | ".join(["pre-training", *[_header(c) for c in columns], "runs"]) + " |",
              "|" + "---|" * (len(columns) + 2)]
    cells = _rendered(rows, columns, _md_cell, lambda t: f"**{t}**", lambda t: f"<u>{t}</u>", "–")
    lines += ["| " + " | ".join([row.label, *c, str(row.runs)]) + " |" for row, c in zip(rows, cells)]
    lines += ["", legend(rows, columns)]
    if note:
        lines += ["", note]
    return "\n".join(lines) + "\n"


def to_latex(rows: list[Row], columns: list[Column], caption: str = "", note: str = "") -> str:
    out = [f"% {caption}"] if caption else []
    out += ["\\begin{tabular}{l" + "c" * len(columns) + "}", "\\toprule",
            " & ".join(["Pre-training", *[_latex(_header(c)) for c in columns]]) + " \\\\", "\\midrule"]
    cells = _rendered(rows, columns, _tex_cell, lambda t: f"\\textbf{{{t}}}", lambda t: f"\\underline{{{t}}}", "--")
    out += [" & ".join([row.label, *c]) + " \\\\" for row, c in zip(rows, cells)]
    out += ["\\bottomrule", "\\end{tabular}", f"{{\\footnotesize {latex_text(legend(rows, columns))}\\par}}"]
    if note:
        out.append(f"{{\\footnotesize {latex_text(note)}\\par}}")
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
