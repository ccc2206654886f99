"""Driving tables in the layout of the paper's Tables 3 and 4.

One row per technique (agent), and per condition (town + weather set) the success rate
of each traffic level (empty, regular, dense) and the traffic-light column (T.L.: % of
lights passed that were crossed in red, over all three levels; "-" where the car met no
light), each as mean ± std over pre-training seeds where the technique was driven from
several (a run in an ``encoder_seedN`` folder is seed N's, as arl-experiment lays them out;
each seed's value its mean over repetitions, the std the sample one, as the probe tables'),
else over the repetitions of its runs (which pool).
``metric="route_completion"`` gives the same layout for the mean % of the route driven,
which still tells techniques apart where none reaches a goal (as at mini scale).

    >>> from arl.report.driving import driving_table, format_table
    >>> rows = driving_table(["runs/drive/bc_seed0", "runs/drive/bc_seed1"])  # doctest: +SKIP
    >>> print(format_table(rows, "markdown"))                                    # doctest: +SKIP
    | Technique | town01 train: Empty | Regular | Dense | T.L. | town02 new: Empty | ...
    | end_to_end (bc_seed0) | 91 ± 1 | 91 ± 4 | 68 ± 5 | 8 ± 1 | ...

A run folder is any folder holding results.json, or a parent of such folders (one
arl-drive call over several conditions writes one sub-folder per condition).
"""

from __future__ import annotations

import csv
import io
import json
import re
import statistics
from pathlib import Path

from arl.progress import bar
from arl.report.probes import paper_order, row_label
from arl.words import TRAFFIC

TOWN_ORDER = {"town01": 0, "town02": 1}
WEATHER_ORDER = {"train": 0, "new": 1}


def results_files(run_dirs) -> list[Path]:
    return [path for path, _ in _results_named(run_dirs)]


def _results_named(run_dirs, labels=None) -> list[tuple[Path, str]]:
    """Each results.json with the row name its folder was given (``""``: the run's own)."""
    found: list[tuple[Path, str]] = []
    for d, label in zip(map(Path, run_dirs), [*(labels or []), *[""] * len(run_dirs)]):
        paths = [d / "results.json"] if (d / "results.json").exists() else sorted(d.rglob("results.json"))
        found += [(path, label) for path in paths]
    if not found:
        raise FileNotFoundError(f"no results.json under {', '.join(map(str, run_dirs))} (arl-drive writes it)")
    return found


def technique(result: dict) -> str:
    """How a row is named: ``label`` when the run set one, else the agent and its model."""
    if result.get("label"):
        return result["label"]
    agent = result.get("agent", {})
    name = agent.get("name", "?")
    if agent.get("model_ckpt"):
        return f"{name} ({Path(agent['model_ckpt']).name})"
    return f"{name} ({agent['affordances']})" if agent.get("affordances") else name


def encoder_seed(path: Path) -> int | None:
    """The pre-training seed a run was driven from: its ``encoder_seedN`` folder, the one
    arl-experiment gives each seed's runs when it drives several (None: not marked)."""
    found = [int(m.group(1)) for part in Path(path).parts if (m := re.fullmatch(r"encoder_seed(\d+)", part))]
    return found[-1] if found else None


def _stat(by_seed: dict[int | None, list[float]]) -> dict:
    """Over seeds where there are several (each one value, its mean), else over the values."""
    if len(by_seed) > 1:
        means = [statistics.fmean(v) for v in by_seed.values() if v]
        return {"mean": statistics.fmean(means) if means else None,
                "std": statistics.stdev(means) if len(means) > 1 else 0.0, "n": len(means)}
    values = next(iter(by_seed.values()), [])
    return {"mean": statistics.fmean(values) if values else None,
            "std": statistics.pstdev(values) if len(values) > 1 else 0.0, "n": len(values)}


METRICS = ("success_rate", "route_completion")


def driving_table(run_dirs, metric: str = "success_rate", progress: bool | None = False,
                  labels: list[str] | None = None) -> list[dict]:
    """Rows ``{"technique", "conditions": {"town01 train": {"empty": {mean, std, n}, ...,
    "tl": {...}}}}`` (``tl`` with the success rate only): labels that name a pre-training
    objective first, in the paper's order and with its names (``bc`` -> Behaviour
    Cloning, as in Tables 1 and 2), then the others in the order first seen.
    ``labels``, one per run folder, names its rows in place of the runs' own labels, so
    that a table can show runs another table made under its own row names (Table 4's
    "five hours labels, 50 h data" is Table 3's BC row, with the same commands)."""
    if metric not in METRICS:
        raise ValueError(f"metric '{metric}' is not one of {', '.join(METRICS)}")
    cells: dict = {}
    for path, label in bar(_results_named(run_dirs, labels), desc="driving runs", unit="run", enabled=progress):
        r = json.loads(path.read_text())
        cond, seed = f"{r['town']} {r['weather']}", encoder_seed(path)
        per = r.get("per_repetition", {})
        c = cells.setdefault(label or technique(r), {}).setdefault(cond, {t: {} for t in TRAFFIC})
        c.setdefault(r["traffic"], {}).setdefault(seed, []).extend(per.get(metric, [r[metric]]))
        if metric == "success_rate":
            tl = c.setdefault("tl", {}).setdefault(seed, [])
            if r.get("lights_passed", 1):  # a car that met no light has no rate ("-"): 0 of 0 is not 0 %
                tl.extend(per.get("red_light_rate", [r["red_light_rate"]]))
    return [{"technique": row_label(name), "conditions": {k: {t: _stat(v) for t, v in c.items()}
                                                           for k, c in cells[name].items()}}
            for name in paper_order(cells)]


def _conditions(rows: list[dict]) -> list[str]:
    conds = {c for r in rows for c in r["conditions"]}

    def key(c):
        town, weather = c.split(" ", 1)
        return TOWN_ORDER.get(town, 9), town, WEATHER_ORDER.get(weather, 9), weather

    return sorted(conds, key=key)


def _columns(rows: list[dict]) -> list[str]:
    """The paper's traffic levels, then any other preset a town plugin brings (in the
    order first seen), then the traffic-light column where there is one."""
    levels = [t for r in rows for c in r["conditions"].values() for t in c if t != "tl"]
    cols = [*TRAFFIC, *dict.fromkeys(t for t in levels if t not in TRAFFIC)]
    return cols + ["tl"] if any("tl" in c for r in rows for c in r["conditions"].values()) else cols


def _cell(stat: dict | None, latex: bool = False) -> str:
    """``mean ± std`` over two or more runs, the value alone over one, "-" where none."""
    if not stat or stat["mean"] is None:
        return "-"
    if stat.get("n", 2) < 2:
        return f"{stat['mean']:.0f}"
    pm = r"$\pm$" if latex else "±"
    return f"{stat['mean']:.0f} {pm} {stat['std']:.0f}"


def _counts(rows: list[dict], light: bool) -> list[int]:
    return [st["n"] for r in rows for c in r["conditions"].values() for t, st in c.items()
            if (t == "tl") == light and st.get("mean") is not None and "n" in st]


def legend(rows: list[dict], metric: str = "success_rate") -> str:
    """One line under a driving table: its columns, ↑/↓, its cells, its "-"."""
    cols = _columns(rows)
    levels = [t for t in cols if t != "tl"]
    what = ("success rate (%) of the routes driven in that traffic, ↑ higher is better" if metric == "success_rate"
            else "mean % of each route driven before its episode ended, ↑ higher is better")
    text = [f"Legend: a row is a technique (the pre-training whose encoder was fine-tuned and drives, or the "
            f"agent); per condition (town and weather set) {' / '.join(t.capitalize() for t in levels)}: {what}"]
    if "tl" in cols:
        text[-1] += ("; T.L.: % of the traffic lights passed that the car crossed on red, over every traffic "
                     "level, ↓ lower is better")
    text[-1] += "."
    runs = _counts(rows, False)
    spread = ("A cell is the mean over pre-training seeds where a row was driven from several, else over its "
              "repetitions")
    if "tl" in cols:
        spread += " (T.L.: over the traffic levels and repetitions where the car met a light)"
    spread += '; "± s" their std where there are two or more, one run shows its value alone'
    if runs:
        spread += f"; runs per cell: {_range(runs)}"
        lights = _counts(rows, True)
        spread += f" (T.L. {_range(lights)})" if lights and _range(lights) != _range(runs) else ""
    text.append(spread + ".")
    missing = []
    for r in rows:
        for c in _conditions(rows):
            for t in cols:
                st = r["conditions"].get(c, {}).get(t)
                if not st or st["mean"] is None:
                    missing.append("the car met no traffic light" if t == "tl" and c in r["conditions"]
                                   else "not driven")
    if missing:
        text.append(f"-: nothing to score ({', '.join(dict.fromkeys(missing))}).")
    return " ".join(text)


def _range(counts: list[int]) -> str:
    return f"{min(counts)}" if min(counts) == max(counts) else f"{min(counts)} to {max(counts)}"


def format_table(rows: list[dict], fmt: str = "markdown", metric: str | None = "success_rate") -> str:
    """``markdown``, ``latex`` (a booktabs tabular as in the paper) or ``csv``; the
    markdown and LaTeX with a legend line for ``metric``'s table (None: without)."""
    conds = _conditions(rows)
    cols = _columns(rows)
    names = {"empty": "Empty", "regular": "Regular", "dense": "Dense", "tl": "T.L."}
    if fmt == "csv":
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(["technique"] + [f"{c} {t} {s}" for c in conds for t in cols for s in ("mean", "std")])
        for r in rows:
            vals = []
            for c in conds:
                for t in cols:
                    st = r["conditions"].get(c, {}).get(t)
                    vals += ["" if not st or st["mean"] is None else round(st[k], 2) for k in ("mean", "std")]
            w.writerow([r["technique"], *vals])
        return buf.getvalue()
    body = [[r["technique"]] + [_cell(r["conditions"].get(c, {}).get(t), fmt == "latex") for c in conds for t in cols]
            for r in rows]
    if fmt == "markdown":
        head = ["Technique"] + [f"{c}: {names.get(t, t)}" if i == 0 else names.get(t, t)
                                for c in conds for i, t in enumerate(cols)]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(b) + " |" for b in body]
        return "\n".join(lines + (["", legend(rows, metric)] if metric else [])) + "\n"
    if fmt == "latex":
        spec = "l" + ("c" + "c" * len(cols)) * len(conds)
        group = " & ".join(rf"& \multicolumn{{{len(cols)}}}{{c}}{{{c}}}" for c in conds)
        sub = " & ".join("& " + " & ".join(names.get(t, t).replace("_", "\\_") for t in cols) for _ in conds)
        lines = [rf"\begin{{tabular}}{{@{{}}{spec}@{{}}}}", r"\toprule", rf" {group} \\",
                 rf"Technique {sub} \\", r"\midrule"]
        for b in body:
            cells = iter(b[1:])
            parts = " & ".join("& " + " & ".join(next(cells) for _ in cols) for _ in conds)
            name = b[0].replace("_", "\\_")
            lines.append(rf"{name} {parts} \\")
        lines += [r"\bottomrule", r"\end{tabular}"]
        if metric:
            from arl.report.table import latex_text

            lines.append(f"{{\\footnotesize {latex_text(legend(rows, metric))}\\par}}")
        return "\n".join(lines) + "\n"
    raise ValueError(f"format '{fmt}' is not one of markdown, latex, csv")
