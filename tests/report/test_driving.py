"""Driving tables from results.json files: grouping, mean ± std, the three formats."""

from __future__ import annotations

import json

import pytest

from arl.report.driving import driving_table, format_table


def _run(root, name, town, weather, traffic, success, red, agent=None, completion=None):
    d = root / name
    d.mkdir(parents=True)
    completion = completion or [s / 2 + 50 for s in success]
    (d / "results.json").write_text(json.dumps({
        "town": town, "weather": weather, "traffic": traffic, "success_rate": sum(success) / len(success),
        "red_light_rate": sum(red) / len(red), "route_completion": sum(completion) / len(completion),
        "agent": agent or {"name": "end_to_end", "model_ckpt": "runs/bc"},
        "per_repetition": {"success_rate": success, "red_light_rate": red, "route_completion": completion}}))
    return d


@pytest.fixture
def runs(tmp_path):
    dirs = [_run(tmp_path, f"s{seed}_{t}", "town01", "train", t, [80.0 + seed * 10], [10.0 + seed * 2])
            for seed in (0, 1) for t in ("empty", "regular", "dense")]
    # one call over two conditions: a parent of sub-folders
    _run(tmp_path / "gt", "town02_dense_new", "town02", "new", "dense", [60.0, 70.0], [0.0, 0.0],
         agent={"name": "affordances", "affordances": "ground_truth", "model_ckpt": None})
    return dirs, tmp_path / "gt"


def test_rows_pool_seeds_and_repetitions(runs):
    dirs, gt = runs
    rows = driving_table([*dirs, gt])
    assert [r["technique"] for r in rows] == ["end_to_end (bc)", "affordances (ground_truth)"]
    cell = rows[0]["conditions"]["town01 train"]
    assert cell["dense"] == {"mean": 85.0, "std": 5.0, "n": 2}
    assert cell["tl"]["mean"] == 11.0 and cell["tl"]["n"] == 6  # all three traffic levels' lights
    assert rows[1]["conditions"]["town02 new"]["dense"]["mean"] == 65.0


def test_a_row_driven_from_three_pre_training_seeds_is_mean_and_std_over_them(tmp_path):
    """arl-experiment drives each seed's model into its encoder_seedN folder: a cell is the
    mean ± (sample) std of the seeds' rates, each seed's its mean over repetitions, as the
    probe tables give the seeds of a row."""
    for seed, (success, red) in enumerate((([40.0, 60.0], [10.0]), ([70.0], [20.0]), ([80.0], [30.0]))):
        _run(tmp_path / "bc" / f"encoder_seed{seed}", "town01_train_dense", "town01", "train", "dense", success, red)
    (row,) = driving_table([tmp_path / "bc"])
    cell = row["conditions"]["town01 train"]
    assert cell["dense"] == {"mean": 66.66666666666667, "std": pytest.approx(15.275, abs=1e-3), "n": 3}  # 50, 70, 80
    assert cell["tl"] == {"mean": 20.0, "std": 10.0, "n": 3}
    assert "| 67 ± 15 | 20 ± 10 |" in format_table([row], "markdown")


def test_formats(runs):
    dirs, gt = runs
    rows = driving_table([*dirs, gt])
    md = format_table(rows, "markdown").splitlines()
    assert md[0].startswith("| Technique | town01 train: Empty | Regular | Dense | T.L. | town02 new: Empty |")
    assert "| end_to_end (bc) | 85 ± 5 | 85 ± 5 | 85 ± 5 | 11 ± 1 | - | - | - | - |" == md[2]
    tex = format_table(rows, "latex")
    assert r"\multicolumn{4}{c}{town01 train}" in tex and r"end\_to\_end (bc) & 85 $\pm$ 5" in tex
    csv_lines = format_table(rows, "csv").splitlines()
    assert csv_lines[0].startswith("technique,town01 train empty mean,town01 train empty std")
    assert csv_lines[1].startswith("end_to_end (bc),85.0,5.0")


def test_a_car_that_met_no_light_has_no_light_rate(tmp_path):
    stuck = _run(tmp_path, "stuck", "town02", "new", "empty", [0.0], [0.0])
    moving = _run(tmp_path, "moving", "town02", "new", "dense", [40.0], [20.0])
    for d, passed in ((stuck, 0), (moving, 5)):
        r = json.loads((d / "results.json").read_text())
        (d / "results.json").write_text(json.dumps({**r, "lights_passed": passed}))
    (row,) = driving_table([stuck])
    assert row["conditions"]["town02 new"]["tl"]["mean"] is None  # shown as "-", not 0
    assert "| 0 | - | - | - |" in format_table([row], "markdown")  # one run: its value alone
    (row,) = driving_table([stuck, moving])
    assert row["conditions"]["town02 new"]["tl"] == {"mean": 20.0, "std": 0.0, "n": 1}  # the light met


def test_route_completion_table_has_no_light_column(runs):
    dirs, gt = runs
    rows = driving_table([*dirs, gt], "route_completion")
    assert rows[0]["conditions"]["town01 train"]["dense"] == {"mean": 92.5, "std": 2.5, "n": 2}
    assert "tl" not in rows[0]["conditions"]["town01 train"]
    md = format_table(rows, "markdown").splitlines()
    assert md[0] == "| Technique | town01 train: Empty | Regular | Dense | town02 new: Empty | Regular | Dense |"
    assert r"\multicolumn{3}{c}{town02 new}" in format_table(rows, "latex")
    with pytest.raises(ValueError, match="metric 'speed' is not one of success_rate, route_completion"):
        driving_table(dirs, "speed")


def test_runs_without_per_repetition_completion_count_once(tmp_path):
    """results.json written before per-repetition completion: its overall mean is one value."""
    d = _run(tmp_path, "old", "town01", "train", "empty", [0.0, 0.0], [0.0, 0.0], completion=[10.0, 30.0])
    r = json.loads((d / "results.json").read_text())
    del r["per_repetition"]["route_completion"]
    (d / "results.json").write_text(json.dumps(r))
    cell = driving_table([d], "route_completion")[0]["conditions"]["town01 train"]["empty"]
    assert cell == {"mean": 20.0, "std": 0.0, "n": 1}


def test_no_results_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no results.json"):
        driving_table([tmp_path])


def test_rows_named_and_ordered_as_in_the_paper(tmp_path):
    for label in ("my agent", "bc end_to_end", "bc", "none"):
        d = _run(tmp_path, label.replace(" ", "_"), "town01", "train", "empty", [50.0], [0.0])
        r = json.loads((d / "results.json").read_text())
        (d / "results.json").write_text(json.dumps({**r, "label": label}))
    names = [r["technique"] for r in driving_table([tmp_path])]
    assert names == ["No pre-training", "Behaviour Cloning", "Behaviour Cloning End to end", "my agent"]


def test_report_markdown_adds_route_completion_below_success(runs):
    from arl.report.run import tables

    dirs, gt = runs
    written = tables("auto", [str(d) for d in (*dirs, gt)], "Table 3")
    success, completion = written["md"].split("Mean route completion (%):")
    assert success.startswith("**Table 3**") and "T.L." in success and "T.L." not in completion
    assert "| end_to_end (bc) | 92 ± 2 | 92 ± 2 | 92 ± 2 | - | - | - |" in completion
    assert "completion" not in written["csv"] + written["tex"]  # the paper's table only


def test_other_rows_keep_the_order_of_the_folders_given(tmp_path):
    """arl-experiment passes its rows' folders in config order (Table 4's labels first)."""
    dirs = [_run(tmp_path, name, "town01", "train", "empty", [0.0], [0.0]) for name in ("b", "a", "c")]
    for d, label in zip(dirs, ("half hour labels, no data", "half hour labels, 5 h data", "bc")):
        r = json.loads((d / "results.json").read_text())
        (d / "results.json").write_text(json.dumps({**r, "label": label}))
    names = [r["technique"] for r in driving_table(dirs)]
    assert names == ["Behaviour Cloning", "half hour labels, no data", "half hour labels, 5 h data"]


def test_labels_name_the_rows_of_runs_another_table_made(tmp_path):
    """Table 4's "five hours labels, 50 h data" is Table 3's BC row, its runs under Table 4's name."""
    dirs = [_run(tmp_path, name, "town01", "train", "empty", [s], [0.0]) for name, s in (("bc", 70.0), ("h5", 40.0))]
    for d, label in zip(dirs, ("bc", "five hours labels, 5 h data")):
        r = json.loads((d / "results.json").read_text())
        (d / "results.json").write_text(json.dumps({**r, "label": label}))
    rows = driving_table(dirs, labels=["five hours labels, 50 h data", ""])  # "": the run's own label
    assert [(r["technique"], r["conditions"]["town01 train"]["empty"]["mean"]) for r in rows] == [
        ("five hours labels, 50 h data", 70.0), ("five hours labels, 5 h data", 40.0)]


@pytest.mark.cli
def test_report_labels_one_per_run_folder(runs, tmp_path):
    from cli_helpers import run_cli

    dirs, gt = runs
    args = ["arl-report", f"runs=[{dirs[0]},{gt}]", "progress=false"]
    table = run_cli(*args, "labels=[mine,'']", f"out_dir={tmp_path / 'report'}").stdout
    assert "| mine | 80 |" in table and "| affordances (ground_truth) |" in table
    proc = run_cli(*args, "labels=[mine]", f"out_dir={tmp_path / 'bad'}", check=False)
    assert proc.returncode != 0 and "labels: 1 given for 2 runs" in proc.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "bad").exists()  # nothing written on bad input
