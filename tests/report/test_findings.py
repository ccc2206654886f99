"""findings.md's verdicts come from run folders: constructed metrics give known verdicts.
The claims are those the recipes declare (conf/recipe/*.yaml), or a recipe built here."""

import csv
import json
import math
import re

import pytest
from omegaconf import OmegaConf

from arl.config import ConfigError
from arl.report import claims as C
from arl.report import findings as F


def probe_run(root, row: str, seed: int, *, psi: float, hv: float = 0.5, hr: float = 0.5, hp: float = 0.3,
              inputs: str = "joint"):
    run = root / "probe" / (row if inputs == "joint" else f"{row}_{inputs}_only") / f"encoder_seed{seed}" / "seed0"
    run.mkdir(parents=True)
    (run / "probe.json").write_text(json.dumps({"label": row, "inputs": inputs}))
    (run / "metrics.json").write_text(json.dumps({
        "pedestrian_hazard": {"f1": hp}, "vehicle_hazard": {"f1": hv}, "red_light": {"f1": hr},
        "relative_angle": {"mae_deg": {"left": psi + 1, "straight": psi - 1, "right": None, "all": psi}}}))


def drive_run(root, row: str, town: str, weather: str, traffic: str, success: int, episodes: int = 25,
              crossed: int = 0, passed: int = 20, completion: float = 50.0, seed: int | None = None):
    """Episode i of every row is the same (route i): the first ``success`` of them succeed,
    the others stop at ``completion`` % of the route."""
    run = root / "drive" / row / (f"encoder_seed{seed}" if seed is not None else "") / f"{town}_{weather}" / traffic
    run.mkdir(parents=True)
    run.joinpath("results.json").write_text(json.dumps({
        "label": row, "town": town, "weather": weather, "traffic": traffic, "episodes": episodes,
        "outcomes": {"success": success}, "red_lights_crossed": crossed, "lights_passed": passed}))
    with open(run / "episodes.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["route", "weather", "seed", "repetition", "outcome", "completion"])
        w.writerows([i, "clear_noon", 100 + i, 0, "success" if i < success else "timeout",
                     100.0 if i < success else completion] for i in range(episodes))


def test_a_probe_row_with_no_spread_is_reported_not_given_p_zero(tmp_path):
    exp = tmp_path / "table1_linear_probe_cpu"
    for seed in range(3):
        for row in ("none", "stdim", "forward", "inverse", "bc"):
            probe_run(exp, row, seed, psi=3.0, hv=0.4 if row == "none" else 0.7, hr=0.6)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "b"]
    outcomes = [outcome for outcome, _ in found.outcomes()]
    assert set(outcomes) == {"no spread"} and found.verdict == "cannot tell"
    assert "12 of 12 comparisons with no spread" in F.to_markdown([found], "cpu")


@pytest.mark.parametrize("action_psi, verdict", [(2.0, "holds"), (9.0, "does not hold"), (5.0, "cannot tell")])
def test_psi_claim_from_constructed_probe_runs(tmp_path, action_psi, verdict):
    exp = tmp_path / "runs" / "table1_linear_probe_cpu"
    jitter = (0.0, 0.1, -0.1)
    for seed, j in enumerate(jitter):
        probe_run(exp, "none", seed, psi=5.0 + j)
        probe_run(exp, "stdim", seed, psi=5.0 - j)
        for row in ("forward", "inverse", "bc"):
            probe_run(exp, row, seed, psi=action_psi + (j if action_psi != 5.0 else 2 * j))
            probe_run(exp, row, seed, psi=50.0, inputs="image")  # the control is not the row
    (found,) = [f for f in F.findings(tmp_path / "runs", "cpu", None) if f.key == "a"]
    assert found.verdict == verdict
    assert len(found.comparisons) == 6 and all(len(c.a_values) == 3 for c in found.comparisons)
    # psi is the mean of the regimes with frames (right has none here): (psi+1 + psi-1) / 2
    assert found.comparisons[0].a_values[0] == pytest.approx(action_psi)


def judged(found) -> list[tuple[C.Comparison, str]]:
    """Each comparison with its outcome after the claim's Holm correction."""
    return [(c, outcome) for c, (outcome, _) in zip(found.comparisons, found.outcomes())]


def test_hazard_claim_reads_f1_as_higher_is_better(tmp_path):
    exp = tmp_path / "table1_linear_probe_cpu"
    for seed, j in enumerate((0.0, 0.01, -0.01)):
        for row in ("none", "stdim", "forward"):
            probe_run(exp, row, seed, psi=3.0, hv=0.40 + j, hr=0.60 + j)
        for row in ("bc", "inverse"):
            probe_run(exp, row, seed, psi=3.0, hv=0.70 + j, hr=0.90 + j)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "b"]
    assert found.verdict == "holds" and {o for _, o in judged(found)} == {"for"}


def test_a_table_cut_short_cannot_tell(tmp_path):
    # the hazard claim with inverse's first seed only: bc's comparisons are for it, but
    # inverse's cannot be tested yet, so the claim waits (and the page says why)
    exp = tmp_path / "table1_linear_probe_cpu"
    for seed, j in enumerate((0.0, 0.01, -0.01)):
        for row in ("none", "stdim", "forward"):
            probe_run(exp, row, seed, psi=3.0, hv=0.40 + j, hr=0.60 + j)
        probe_run(exp, "bc", seed, psi=3.0, hv=0.70 + j, hr=0.90 + j)
    probe_run(exp, "inverse", 0, psi=3.0, hv=0.70, hr=0.90)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "b"]
    outcomes = [o for _, o in judged(found)]
    assert outcomes.count("for") == 6 and outcomes.count("missing") == 6
    assert found.verdict == "cannot tell"
    assert "6 of 12 comparisons missing" in F.to_markdown([found], "cpu")


def test_driving_claims_test_paired_episodes(tmp_path):
    supp = tmp_path / "supp_bc_driving_vs_pretraining_cpu"
    for town, weather in (("town01", "train"), ("town02", "new")):
        for traffic in ("empty", "regular", "dense"):
            drive_run(supp, "bc", town, weather, traffic, success=22, crossed=1)
            drive_run(supp, "bc end_to_end", town, weather, traffic, success=5, crossed=12)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "d"]
    assert found.verdict == "holds"
    assert len(found.comparisons) == 8  # 6 success cells and the red lights of each town
    assert {c.test for c in found.comparisons} == {"McNemar", "CMH"}
    red = [(c, o) for c, o in judged(found) if c.metric.startswith("red_light")]
    assert all(c.lower_is_better and o == "for" for c, o in red)


def test_the_paired_test_sees_what_fisher_over_the_counts_cannot(tmp_path):
    """12 against 6 successes of 25, bc's a superset of the other's: Fisher's exact test on
    the counts gives p = 0.14; the pairs show 6 episodes only bc won and none the other way
    (McNemar's mid-p 2/64 - 1/64 = 0.016)."""
    from scipy import stats

    supp = tmp_path / "supp_bc_driving_vs_pretraining_cpu"
    drive_run(supp, "bc", "town01", "train", "dense", success=12)
    drive_run(supp, "bc end_to_end", "town01", "train", "dense", success=6)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "d"]
    success = found.comparisons[0]
    assert stats.fisher_exact([[12, 13], [6, 19]]).pvalue > 0.1
    assert success.tested.p == pytest.approx(1 / 64) and judged(found)[0][1] == "for"


def test_seeds_are_strata_of_one_paired_test_and_the_values_per_seed(tmp_path):
    """Three pre-training seeds a row (encoder_seedN folders): the discordant episodes add up
    over seeds and traffic levels, the values shown are one per seed."""
    t3 = tmp_path / "table3_driving_cpu"
    for seed, (k_bc, k_none) in enumerate(((10, 8), (12, 9), (11, 10))):
        for traffic in ("empty", "regular", "dense"):
            drive_run(t3, "bc", "town01", "train", traffic, success=k_bc, seed=seed)
            drive_run(t3, "none", "town01", "train", traffic, success=k_none, seed=seed + 3)  # any seeds pair
    rows = F.drive_rows(t3 / "drive")
    cmp = C.town_comparison(rows, "bc", "none", "success", "town01 train")
    assert cmp.a_values == [40.0, 48.0, 44.0] and cmp.b_values == [32.0, 36.0, 40.0]
    assert cmp.test == "McNemar" and cmp.tested.statistic == pytest.approx(18 / math.sqrt(18))  # 3 x (2+3+1)
    assert "44.00 ± 4.00 (n=3)" in cmp.line("for", 0.01)


def test_rows_that_never_succeed_are_ordered_by_route_completion(tmp_path):
    t3 = tmp_path / "table3_driving_cpu"
    for traffic in ("empty", "regular", "dense"):
        drive_run(t3, "bc", "town02", "new", traffic, success=0, completion=30.0)
        drive_run(t3, "none", "town02", "new", traffic, success=0, completion=5.0)
        drive_run(t3, "stdim", "town02", "new", traffic, success=0, completion=5.0)
    rows = F.drive_rows(t3 / "drive")
    moved = C.town_comparison(rows, "bc", "none", "success", "town02 new")
    assert moved.test == "Wilcoxon" and moved.tested.p < 1e-10 and moved.entry[1] == "for"
    same = C.town_comparison(rows, "none", "stdim", "success", "town02 new")
    assert same.tested is None and same.state == "no events"  # every episode ties on both


def test_a_driver_that_meets_no_light_is_no_events_not_missing(tmp_path):
    """BC stands still in town02 and passes no light: its red-light comparison there cannot
    be tested, yet both rows ran; it leaves the claim's denominator."""
    supp = tmp_path / "supp_bc_driving_vs_pretraining_cpu"
    for town, weather in (("town01", "train"), ("town02", "new")):
        for traffic in ("empty", "regular", "dense"):
            stuck = town == "town02"
            drive_run(supp, "bc", town, weather, traffic, success=0 if stuck else 22, crossed=0 if stuck else 1,
                      passed=0 if stuck else 20)
            drive_run(supp, "bc end_to_end", town, weather, traffic, success=12, crossed=12)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "d"]
    outcomes = {c.metric: o for c, o in judged(found)}
    assert outcomes["red_light % town02 new"] == "no events"
    assert [outcomes[f"success % town02 new {t}"] for t in ("dense", "empty", "regular")] == ["against"] * 3
    assert outcomes["red_light % town01 train"] == "for"
    assert found.verdict == "cannot tell"  # 4 for (town01), 3 against (town02)
    text = F.to_markdown([found], "cpu")
    assert "1 of 8 comparisons with no events" in text and "missing" not in text.split("## (d)")[1]
    assert "not counted: red_light % town02 new bc vs bc end_to_end)" in text  # which rows, not only the metric
    # the same driver with town02 not run at all: those comparisons are missing
    for p in supp.joinpath("drive", "bc").glob("town02_new/*/results.json"):
        p.unlink()
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "d"]
    assert {c.metric: o for c, o in judged(found)}["red_light % town02 new"] == "missing"


AMOUNTS = ("no data", "5 h data", "20 h data", "50 h data")
CONDITIONS = (("town01", "train"), ("town02", "new"))


TREND = {"key": "e", "claim": "More data drives better", "quote": "a correlation", "source": "Table 4",
         "compare": [{"trend": True, "metrics": ["success"], "conditions": "recipe"}]}


def table4_recipe(conditions=CONDITIONS):
    """Table 4 as a recipe built in code: what its trend claim reads (the rows in order,
    the labelled sets, the conditions)."""
    return OmegaConf.create({"name": "t4", "pretrain": [{"label": a} for a in AMOUNTS],
                             "labelled": {"labels": ["half_hour", "five_hours"]},
                             "drive": {"traffic": ["empty", "regular", "dense"],
                                       "conditions": [{"town": t, "weather": w} for t, w in conditions]},
                             "claims": [TREND]})


def data_amount_finding(experiments):
    """The trend claim of ``table4_recipe`` on the runs in ``experiments``/t4_cpu."""
    (found,) = F.findings(experiments, "cpu", None, recipes={"t4": table4_recipe()})
    return found


def table4_runs(root, labels=("half hour labels", "five hours labels"), step=(7, 7), conditions=CONDITIONS):
    """Each amount of data ``step`` more successes (of 25 per traffic level) per condition than the last."""
    for lab in labels:
        for (town, weather), more in zip(conditions, step):
            for i, amount in enumerate(AMOUNTS):
                for traffic in ("empty", "regular", "dense"):
                    drive_run(root, f"{lab}, {amount}", town, weather, traffic, success=2 + i * more)


def test_data_amount_claim_is_a_trend_over_the_amounts(tmp_path):
    table4_runs(tmp_path / "t4_cpu", step=(2, 0))  # town02 flat
    found = data_amount_finding(tmp_path)
    assert len(found.comparisons) == 2 * 2  # labelled sets x conditions: one trend each
    outcomes = {c.metric: o for c, o in judged(found)}
    # 6, 12, 18 and 24 successes of 75: a trend no step of 6 would show
    assert outcomes["success % town01 train, trend over 4 amounts (8.0 → 16.0 → 24.0 → 32.0) with "
                    "five hours labels"] == "for"
    assert outcomes["success % town02 new, trend over 4 amounts (8.0 → 8.0 → 8.0 → 8.0) with "
                    "half hour labels"] == "neither"
    assert found.verdict == "holds"  # 2 of 4 for, none against
    assert {c.test for c in found.comparisons} == {"trend"}


def test_data_amount_claim_that_falls_does_not_hold_and_zero_rows_are_no_events(tmp_path):
    for lab in ("half hour labels", "five hours labels"):
        for i, amount in enumerate(AMOUNTS):
            for traffic in ("empty", "regular", "dense"):
                drive_run(tmp_path / "t4_cpu", f"{lab}, {amount}", "town01", "train", traffic, success=12 - 4 * i)
                drive_run(tmp_path / "t4_cpu", f"{lab}, {amount}", "town02", "new", traffic, success=0)
    found = data_amount_finding(tmp_path)
    assert [o for _, o in judged(found)] == ["against", "no events"] * 2
    assert found.verdict == "does not hold"


def test_data_amount_rows_not_run_yet_are_missing(tmp_path):
    """Half of Table 4 run: its other labelled set waits, the claim with it."""
    table4_runs(tmp_path / "t4_cpu", labels=("five hours labels",), step=(7, 7))
    found = data_amount_finding(tmp_path)
    assert [o for _, o in judged(found)] == ["missing", "missing", "for", "for"]
    assert found.verdict == "cannot tell"


def test_ground_truth_claim_counts_failures(tmp_path):
    gt = tmp_path / "gt"
    drive_run(gt, "gt", "town01", "train", "dense", success=25)
    drive_run(gt, "gt", "town02", "new", "dense", success=20)
    (found,) = [f for f in F.findings(tmp_path, "cpu", gt / "drive") if f.key == "f"]
    assert found.verdict == "holds" and "25 of 25" in found.note
    drive_run(gt, "gt2", "town01", "new", "dense", success=24)
    (found,) = [f for f in F.findings(tmp_path, "cpu", gt / "drive") if f.key == "f"]
    assert found.verdict == "does not hold"


def test_missing_tables_cannot_tell_and_the_page_is_written(tmp_path):
    out = tmp_path / "findings.md"
    (tmp_path / "runs" / "table1_linear_probe_cpu").mkdir(parents=True)  # an experiment that has run nothing yet
    text = F.write(tmp_path / "runs", "cpu", out)
    assert out.read_text() == text
    assert text.count("| **cannot tell** |") == 7  # claims a-f and h, nothing to test them on


@pytest.mark.parametrize("experiments,ground_truth,line", [
    ("nope", None, "--experiments: {tmp}/nope is not a folder"),
    (".", None, "--experiments: {tmp} holds no experiment folder of scale cpu "
                "(such as supp_bc_driving_vs_pretraining_cpu)"),
    ("runs", "gt", "--ground-truth: {tmp}/gt is not a folder"),
])
def test_a_mistyped_folder_is_refused_and_the_page_is_kept(experiments, ground_truth, line, tmp_path):
    """A page of nothing but "missing" would replace the page of results."""
    (tmp_path / "runs" / "table3_driving_cpu").mkdir(parents=True)
    out = tmp_path / "findings.md"
    out.write_text("the committed page")
    with pytest.raises(ConfigError) as exc:
        F.write((tmp_path / experiments).resolve(), "cpu", out, ground_truth and tmp_path / ground_truth)
    assert str(exc.value) == line.format(tmp=tmp_path)
    assert out.read_text() == "the committed page"


def test_peers_are_judged_on_probes_and_on_driving_per_town(tmp_path):
    t3 = tmp_path / "table3_driving_cpu"
    for town, weather in (("town01", "train"), ("town02", "new")):
        stuck = town == "town02"  # nobody moves there: no light passed, no success, the same completion
        for traffic in ("empty", "regular", "dense"):
            drive_run(t3, "aco", town, weather, traffic, success=0 if stuck else 20, crossed=0 if stuck else 1,
                      passed=0 if stuck else 20)
            for row in ("bc", "inverse"):
                drive_run(t3, row, town, weather, traffic, success=0 if stuck else 8, crossed=0 if stuck else 12,
                          passed=0 if stuck else 20)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "g"]
    outcomes = {(c.metric, c.b): o for c, o in judged(found)}
    assert len(outcomes) == 8  # aco against bc and inverse: success and red light, per town; no ego_motion row
    for b in ("bc", "inverse"):
        assert outcomes[("success % town01 train", b)] == outcomes[("red_light % town01 train", b)] == "for"
        assert outcomes[("success % town02 new", b)] == outcomes[("red_light % town02 new", b)] == "no events"
    pooled = next(c for c in found.comparisons if c.metric == "success % town01 train")
    assert pooled.a_values == [80.0] and pooled.b_values == [32.0]  # 60 and 24 of 75 episodes
    assert found.verdict == "holds"  # 4 for, 4 not counted
    for p in t3.joinpath("drive", "aco").glob("town02_new/*/results.json"):
        p.unlink()  # the peer not driven in the new town: its comparisons there wait
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "g"]
    assert {c.metric: o for c, o in judged(found)}["success % town02 new"] == "missing"
    assert found.verdict == "cannot tell"


def test_driving_claim_compares_bc_and_inverse_with_the_other_rows_per_town(tmp_path):
    t3 = tmp_path / "table3_driving_cpu"
    success = {"bc": (20, 10), "inverse": (18, 9), "none": (5, 0), "stdim": (6, 0), "forward": (15, 9)}
    for row, (home, new) in success.items():
        for town, weather, k in (("town01", "train", home), ("town02", "new", new)):
            for traffic in ("empty", "regular", "dense"):
                drive_run(t3, row, town, weather, traffic, success=k)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "h"]
    outcomes = {(c.metric, c.a, c.b): o for c, o in judged(found)}
    assert len(outcomes) == 12  # bc and inverse against none, stdim and forward, per town; no imagenet row here
    for town in ("town01 train", "town02 new"):
        for a in ("bc", "inverse"):
            assert outcomes[(f"success % {town}", a, "none")] == outcomes[(f"success % {town}", a, "stdim")] == "for"
    assert outcomes[("success % town02 new", "bc", "forward")] == "neither"  # 3 episodes only bc won
    assert outcomes[("success % town02 new", "inverse", "forward")] == "no events"  # the same 9 episodes
    assert found.verdict == "holds"
    for traffic in ("empty", "regular", "dense"):
        drive_run(t3, "imagenet", "town01", "train", traffic, success=25)
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "h"]
    against = [c for c, o in judged(found) if o == "against"]
    assert [(c.b, c.metric) for c in against] == [("imagenet", "success % town01 train")] * 2
    assert {o for c, o in judged(found) if c.b == "imagenet" and "town02" in c.metric} == {"missing"}


def test_a_row_another_experiment_ran_is_read_under_the_borrowing_experiments_name(tmp_path):
    """Table 4's five hours labels, 50 h data is Table 3's BC row: read from its folder, the
    claim tests it, and the page says where it came from."""
    conditions = [(c.town, c.weather) for c in F.composed_recipes("cpu")["table4_data_ablation"].drive.conditions]
    table4_runs(tmp_path / "table4_data_ablation_cpu", labels=("five hours labels",), step=(7,) * len(conditions),
                conditions=conditions)
    t4 = tmp_path / "table4_data_ablation_cpu" / "drive"
    for amount in ("no data", "50 h data"):
        row = t4 / f"five hours labels, {amount}"
        row.rename(tmp_path / amount)  # another experiment's folder, its label what that one called it
        for p in (tmp_path / amount).rglob("results.json"):
            p.write_text(p.read_text().replace(f"five hours labels, {amount}", "bc"))
    (found,) = [f for f in F.findings(tmp_path, "cpu", None) if f.key == "e"]
    assert {o for c, o in judged(found) if "five hours" in c.metric} == {"missing"}
    borrowed = [F.borrowed_row(f"table4_data_ablation:five hours labels, {amount}={tmp_path / amount}")
                for amount in ("no data", "50 h data")]
    (found,) = [f for f in F.findings(tmp_path, "cpu", None, borrowed) if f.key == "e"]
    assert {o for c, o in judged(found) if "five hours" in c.metric} == {"for"}
    text = F.write(tmp_path, "cpu", tmp_path / "findings.md", None, borrowed)
    assert f"table4_data_ablation's \"five hours labels, 50 h data\" from `{tmp_path / '50 h data'}`" in text


def test_the_rows_a_recipe_borrows_are_read_from_the_lenders_folders(tmp_path):
    """Table 4's recipe borrows Table 3's none and BC rows (drive.borrows): where Table 3
    has driven them, the page reads them under Table 4's names with no --row, and says so."""
    conditions = [(c.town, c.weather) for c in F.composed_recipes("cpu")["table4_data_ablation"].drive.conditions]
    table4_runs(tmp_path / "table4_data_ablation_cpu", labels=("five hours labels",), step=(7,) * len(conditions),
                conditions=conditions)
    t3 = tmp_path / "table3_driving_cpu" / "drive"
    t3.mkdir(parents=True)
    for amount, lender in (("no data", "none"), ("50 h data", "bc")):
        (tmp_path / "table4_data_ablation_cpu" / "drive" / f"five hours labels, {amount}").rename(t3 / lender)
        for p in (t3 / lender).rglob("results.json"):
            p.write_text(p.read_text().replace(f"five hours labels, {amount}", lender))
    from arl.cli.main import main
    from arl.experiment.borrow import borrowed_runs

    main(["findings", "--experiments", str(tmp_path), "--scale", "cpu", "--out", str(tmp_path / "findings.md")])
    text = (tmp_path / "findings.md").read_text()
    borrowed = borrowed_runs(tmp_path, "cpu")
    assert borrowed == [("supp_bc_driving_vs_pretraining", "bc", t3 / "bc"),  # the supplement's BC row too
                        ("table4_data_ablation", "five hours labels, no data", t3 / "none"),
                        ("table4_data_ablation", "five hours labels, 50 h data", t3 / "bc")]
    (found,) = [f for f in F.findings(tmp_path, "cpu", None, borrowed) if f.key == "e"]
    assert {o for c, o in judged(found) if "five hours" in c.metric} == {"for"}
    assert f"table4_data_ablation's \"five hours labels, 50 h data\" from `{t3 / 'bc'}`" in text


@pytest.mark.parametrize("spec", ["table4_data_ablation", "table4_data_ablation:bc"])
def test_a_malformed_borrowed_row_is_refused_naming_it(spec):
    with pytest.raises(ConfigError, match=re.escape(f"--row '{spec}': expected EXPERIMENT:LABEL=FOLDER")):
        F.borrowed_row(spec)


def test_a_row_borrowed_into_an_experiment_no_claim_reads_is_refused(tmp_path):
    with pytest.raises(ConfigError, match=re.escape("--row table4:bc=runs/x: unknown experiment 'table4'; the claims "
                                                    "read ")) as exc:
        F.findings(tmp_path, "cpu", None, [F.borrowed_row("table4:bc=runs/x")])
    assert "table4_data_ablation" in str(exc.value)


def test_a_borrowed_folder_must_hold_one_row(tmp_path):
    t3 = tmp_path / "table3_driving_cpu"
    for row in ("bc", "none"):
        drive_run(t3, row, "town01", "train", "empty", success=5)
    for folder, found in ((tmp_path / "nope", "no drive runs"), (t3 / "drive", "the rows 'bc', 'none'")):
        message = f"{folder}: one row's drive runs expected for 'x', found {found}"
        with pytest.raises(FileNotFoundError, match=re.escape(message)):
            F.findings(tmp_path, "cpu", None, [("table4_data_ablation", "x", folder)])


def test_the_command_refuses_a_bad_row_in_one_line_and_writes_no_page(tmp_path, capsys):
    from arl.cli.main import main

    out = tmp_path / "findings.md"
    with pytest.raises(SystemExit) as exc:
        main(["findings", "--experiments", str(tmp_path), "--row", "table4_data_ablation:x", "--out", str(out)])
    assert exc.value.code == 2 and not out.exists()
    assert capsys.readouterr().err == "error: --row 'table4_data_ablation:x': expected EXPERIMENT:LABEL=FOLDER\n"


def documented_findings_command(readme: str) -> list[str]:
    """The arguments of the `arl findings` command docs/results/README.md gives for the committed page."""
    import shlex

    block = readme.split("## findings.md", 1)[1].split("\n\n", 2)[1]
    lines = [line.strip().rstrip("\\") for line in block.splitlines()]
    runs = lines[0].removeprefix("R=")
    return shlex.split(" ".join(lines[1:]).replace("$R", runs))


def test_the_committed_findings_page_is_what_its_documented_command_gives(monkeypatch, tmp_path):
    """docs/results/findings.md is the page the command above it in docs/results/README.md
    writes from the runs committed beside it: a change to the rule, the runs or the command
    shows here until the page is written again."""
    from pathlib import Path

    from arl.cli.main import main

    monkeypatch.chdir(Path(__file__).parents[2])
    args = documented_findings_command(Path("docs/results/README.md").read_text())
    assert args[:2] == ["arl", "findings"] and "--out" in args
    out = args.index("--out")
    page = Path(args[out + 1])
    args[out + 1] = str(tmp_path / "findings.md")
    main(args[1:])
    assert (tmp_path / "findings.md").read_text() == page.read_text()


# ---- a recipe's own claims

MY_RECIPE = """\
name: my_recipe
pretrain:
  - {label: none, objective: none, dataset: expert}
  - {label: mine, objective: my_objective, dataset: expert}
claims:
  - key: z
    claim: My objective beats no pre-training on red light
    quote: "my objective sees the lights"
    source: My table (linear probes)
    compare:
      - {rows: [mine], against: [none], metrics: [red_light.f1, vehicle_hazard.f1]}
"""


def my_recipe(text: str = MY_RECIPE):
    """A third party's recipe, its claims declared in its YAML as arl's recipes declare theirs."""
    return {"my_recipe": OmegaConf.create(text)}


def test_a_claim_declared_in_a_recipes_yaml_gives_its_verdict_line(tmp_path):
    exp = tmp_path / "my_recipe_cpu"
    for seed, j in enumerate((0.0, 0.01, -0.01)):
        probe_run(exp, "none", seed, psi=3.0, hv=0.40 + j, hr=0.60 + j)
        probe_run(exp, "mine", seed, psi=3.0, hv=0.40 - j, hr=0.90 + j)  # the same vehicle hazard
    text = F.write(tmp_path, "cpu", tmp_path / "findings.md", recipes=my_recipe())
    assert "| (z) | My objective beats no pre-training on red light | **holds** |" in text
    assert "## (z) My objective beats no pre-training on red light: holds" in text
    assert "\n> my objective sees the lights\n" in text and "From My table (linear probes)." in text
    (red,) = [line for line in text.splitlines() if line.startswith("| red_light.f1 | mine |")]
    assert "| higher is better | Welch |" in red and red.endswith("| for | – |")
    (vehicle,) = [line for line in text.splitlines() if line.startswith("| vehicle_hazard.f1 | mine |")]
    assert "| neither |" in vehicle  # one of the two for, none against: it holds


@pytest.mark.parametrize("right, wrong, key", [
    ("quote:", "qoute:", "claims[0].qoute"),
    ("against:", "agianst:", "claims[0].compare[0].agianst"),
])
def test_a_misspelt_claim_key_is_refused_in_one_line_naming_it(tmp_path, right, wrong, key):
    with pytest.raises(ConfigError) as exc:
        F.findings(tmp_path, "cpu", None, recipes=my_recipe(MY_RECIPE.replace(right, wrong)))
    message = str(exc.value)
    assert message.startswith(f"recipe my_recipe: {key}: unknown key") and "\n" not in message


def test_the_recipe_schema_refuses_a_misspelt_claim_key_before_an_experiment_runs():
    """arl-experiment types the recipe's claims as it types the rest of the recipe."""
    import copy

    from omegaconf import open_dict

    from arl.experiment.run import check_recipe

    cfg = copy.deepcopy(F.composed_recipes("cpu")["table1_linear_probe"])
    check_recipe(cfg)
    with open_dict(cfg):
        cfg.claims[0].sorce = "Table 1"
    with pytest.raises(ConfigError, match=r"^claims\[0\]\.sorce: unknown key; did you mean claims\[0\]\.source\?"):
        check_recipe(cfg)


def test_a_comparison_set_of_a_recipe_that_does_not_exist_is_refused(tmp_path):
    text = MY_RECIPE.replace("{rows: [mine]", "{recipe: nope, rows: [mine]")
    with pytest.raises(ConfigError, match=re.escape("recipe my_recipe: claims[0].compare[0].recipe: unknown recipe "
                                                    "'nope'; the recipes are my_recipe")):
        F.findings(tmp_path, "cpu", None, recipes=my_recipe(text))
