"""What a table says about itself (issue #37): the legend under every table arl-report
writes, bold only for a single best, "±" only over two or more runs, the smoke-scale note.
Each test builds its runs by hand (probe.json + metrics.json, as arl-probe writes them)."""

from __future__ import annotations

import json

from arl.report.driving import driving_table, format_table
from arl.report.run import tables
from arl.report.table import SMOKE_NOTE, Column, Row, marks, to_latex, to_markdown

COLUMNS = [
    {"key": "pedestrian_hazard.f1", "title": "hp", "group": "F1", "higher_is_better": True, "scale": 100.0,
     "decimals": 0},
    {"key": "vehicle_hazard.f1", "title": "hv", "group": "F1", "higher_is_better": True, "scale": 100.0,
     "decimals": 0},
    *({"key": f"relative_angle.mae_deg.{part}", "title": part, "group": "MAE°", "higher_is_better": False,
       "scale": 1.0, "decimals": 2} for part in ("left", "straight", "right", "all")),
]


def _probe_runs(root, rows: dict[str, list[tuple]], test="data/cpu_t2_test_1h"):
    """``rows``: label -> one (hp, hv, left, straight, right, all) per seed (None: nothing to score)."""
    for label, seeds in rows.items():
        for seed, (hp, hv, left, straight, right, whole) in enumerate(seeds):
            run = root / label / f"seed{seed}"
            run.mkdir(parents=True)
            (run / "metrics.json").write_text(json.dumps({
                "pedestrian_hazard": {"f1": hp}, "vehicle_hazard": {"f1": hv},
                "relative_angle": {"mae_deg": {"left": left, "straight": straight, "right": right, "all": whole}}}))
            (run / "probe.json").write_text(json.dumps({"label": label, "test": test, "train": "data/x_labelled",
                                                        "columns": COLUMNS}))
    return [str(root / label) for label in rows]


def _row(md: str, label: str) -> list[str]:
    line = next(x for x in md.splitlines() if x.startswith(f"| {label} |"))
    return [c.strip() for c in line.strip("|").split("|")][1:]


def test_the_quick_start_table_reads_as_the_issue_asks(tmp_path):
    """The quick start's case: one run a row, a zero F1 on both rows, no right-turn frame,
    at mini scale."""
    folders = _probe_runs(tmp_path, {"none": [(0.38, 0.0, 8.63, 1.64, None, 2.02)],
                                     "bc": [(0.48, 0.0, 12.31, 1.88, None, 2.44)]}, test="data/mini_t2_test_1h")
    md = tables("probe", folders, "Quick start")["md"]
    assert _row(md, "No pre-training") == ["38", "0", "**8.63**", "**1.64**", "–", "**2.02**", "1"]
    assert _row(md, "Behaviour Cloning") == ["**48**", "0", "12.31", "1.88", "–", "2.44", "1"]  # no bold 0, no ±
    legend = next(x for x in md.splitlines() if x.startswith("Legend: "))
    for words in ("F1 hp / hv: F1 (%) of the positives of pedestrian hazard and vehicle hazard, ↑ higher is better",
                  "MAE° left / straight / right / all: mean absolute error in degrees of ψ",
                  "↓ lower is better", "(`runs`: 1 each)", '"± s" their sample std where there are two or more',
                  "one run shows its value alone", "a tie for the best",
                  "–: nothing to score (MAE° right: the test set has no frame of that regime)"):
        assert words in legend, words
    assert SMOKE_NOTE in md and "smoke scale" in SMOKE_NOTE and "docs/results" in SMOKE_NOTE
    tex = tables("probe", folders, "Quick start")["tex"]
    assert "\\footnotesize Legend: F1 hp / hv: F1 (\\%)" in tex and "smoke scale" in tex
    assert "$38$ & $0$" in tex and "\\pm" not in tex.split("\\end{tabular}")[0]


def test_no_smoke_note_at_cpu_scale(tmp_path):
    folders = _probe_runs(tmp_path, {"none": [(0.3, 0.4, 9.0, 2.0, 9.0, 3.0)]})
    assert "smoke" not in tables("probe", folders, "")["md"]


def test_std_only_over_two_or_more_runs_and_a_short_cell_says_its_runs(tmp_path):
    folders = _probe_runs(tmp_path, {"bc": [(0.4, 0.5, 8.0, 2.0, 6.0, 3.0), (0.6, None, 10.0, 2.0, 8.0, 3.0)]})
    md = tables("probe", folders, "")["md"]
    assert _row(md, "Behaviour Cloning") == ["50 ± 14", "50 (n=1)", "9.00 ± 1.41", "2.00 ± 0.00", "7.00 ± 1.41",
                                             "3.00 ± 0.00", "2"]
    assert "(n=k): a cell over k of its row's runs" in md and "(`runs`: 2 each)" in md


def _rows(values: dict[str, list[float]]) -> list[Row]:
    return [Row(label, {"f1": v}) for label, v in values.items()]


F1 = [Column("f1", "hp", "F1", True, 100.0, 0)]


def test_a_tie_for_the_best_is_not_bold():
    """Two rows whose rounded values tie for the best: neither is bold, both underlined."""
    rows = _rows({"A": [0.801], "B": [0.799], "C": [0.5]})
    assert marks(rows, F1) == {("A", "f1"): "near", ("B", "f1"): "near"}
    md = to_markdown(rows, F1)
    assert "**" not in md and "| A | <u>80</u> | 1 |" in md and "| C | 50 | 1 |" in md
    assert "\\textbf" not in to_latex(rows, F1)


def test_a_single_best_is_bold_and_near_ones_underlined():
    rows = _rows({"A": [0.80, 0.84], "B": [0.79, 0.81], "C": [0.50, 0.52]})
    assert marks(rows, F1) == {("A", "f1"): "best", ("B", "f1"): "near"}
    assert "| A | **82 ± 3** | 2 |" in to_markdown(rows, F1)


def test_no_marks_in_a_column_without_information():
    assert marks(_rows({"A": [0.0], "B": [0.0], "C": [0.0]}), F1) == {}  # every value the same
    assert marks(_rows({"A": [0.2, 0.3], "B": [0.25]}), F1) == {}         # the same as shown: 25
    assert marks(_rows({"A": [0.9]}), F1) == {}                           # one row
    assert marks(_rows({"A": [0.9], "B": [None]}), F1) == {}              # one row with a value
    assert "**" not in to_markdown(_rows({"A": [0.0], "B": [0.0]}), F1)


def _drive_run(root, name, traffic, success, red, lights=1):
    d = root / name
    d.mkdir(parents=True)
    (d / "results.json").write_text(json.dumps({
        "town": "town01", "weather": "train", "traffic": traffic, "success_rate": sum(success) / len(success),
        "red_light_rate": sum(red) / len(red), "route_completion": 50.0, "lights_passed": lights,
        "agent": {"name": "affordances", "model_ckpt": "runs/experiments/table3_driving_mini/probe/bc/seed0"},
        "label": "bc", "per_repetition": {"success_rate": success, "red_light_rate": red}}))
    return d


def test_driving_tables_have_a_legend_and_no_spread_over_one_run(tmp_path):
    _drive_run(tmp_path, "empty", "empty", [40.0], [10.0])
    _drive_run(tmp_path, "regular", "regular", [20.0, 30.0], [0.0, 20.0])
    _drive_run(tmp_path, "dense", "dense", [0.0], [0.0], lights=0)
    rows = driving_table([tmp_path])
    md = format_table(rows, "markdown")
    assert "| Behaviour Cloning | 40 | 25 ± 5 | 0 | 10 ± 8 |" in md
    legend = md.splitlines()[-1]
    for words in ("Empty / Regular / Dense: success rate (%)", "↑ higher is better",
                  "T.L.: % of the traffic lights passed that the car crossed on red", "↓ lower is better",
                  "one run shows its value alone", "runs per cell: 1 to 2 (T.L. 3)"):
        assert words in legend, words
    assert "\\footnotesize Legend:" in format_table(rows, "latex")
    assert format_table(rows, "csv").splitlines()[0].startswith("technique,")  # the CSV is data only
    written = tables("drive", [str(tmp_path)], "T")
    assert written["md"].count("Legend: ") == 2 and "mean % of each route driven" in written["md"]
    assert SMOKE_NOTE in written["md"]  # driven from a *_mini experiment's model


def test_a_cell_that_met_no_light_says_why(tmp_path):
    _drive_run(tmp_path, "dense", "dense", [0.0], [0.0], lights=0)
    md = format_table(driving_table([tmp_path]), "markdown")
    assert "| Behaviour Cloning | - | - | 0 | - |" in md
    assert "-: nothing to score (not driven, the car met no traffic light)." in md
