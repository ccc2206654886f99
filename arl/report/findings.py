"""``docs/results/findings.md``: each of the paper's claims, tested on run folders.

A verdict is computed from the runs, never typed in. Every claim is a set of pairwise
comparisons, each a test:

- probe tables (linear probes, several pre-training seeds per row): a two-sided Welch
  t-test over the runs of the two rows (one run per pre-training seed), at ``ALPHA``;
- driving tables (one encoder per row, the paper drives one): Fisher's exact test on the
  episodes, successes out of episodes (and red lights crossed out of lights passed).

A comparison is *for* the claim (significantly in its direction), *against* it
(significantly the other way) or *neither*, or *missing* where the runs cannot make it (a
row not run, or with fewer than two runs for a Welch test). A driving comparison whose rows
both ran but one of them never met the event it counts (a car that never moved passes no
traffic light) has *no events*: the runs are complete and there is nothing to test, so it
counts as *neither*, not as missing (the claim is judged on the comparisons the completed
runs can make, and it still needs half of all its comparisons for it to hold). A claim
**holds** when at least half of its comparisons are for it and none against; it **does not
hold** when more are against it than for it; otherwise the runs **cannot tell**. So
"holds" needs differences larger than the spread over seeds, and a claim the runs
contradict is reported as not holding. A claim with missing comparisons is given a verdict only
where every outcome those comparisons could have gives the same one (seven against and two for
stays "does not hold" whatever four missing ones would say); otherwise it cannot tell: judged
on the comparisons that happen to be there, an experiment cut short would read as a result.
"""

from __future__ import annotations

import json
import math
import statistics
from dataclasses import dataclass, field
from pathlib import Path

ALPHA = 0.05
REGIMES = ("left", "straight", "right")
PROBE_TEST = f"two-sided Welch t-test over pre-training seeds, alpha {ALPHA}"
DRIVE_TEST = f"Fisher's exact test over episodes, alpha {ALPHA}"


@dataclass
class Comparison:
    """``a`` against ``b`` on one metric; ``for_claim`` when the claim says ``a`` is better."""

    metric: str
    a: str
    b: str
    a_values: list[float]
    b_values: list[float]
    lower_is_better: bool
    p: float | None
    test: str
    ran: bool = False  # both rows ran: no p-value then means no events, not a missing row
    unit: str = "seeds"  # what the test counts per row: seeds, episodes or lights

    @property
    def runs_for_power(self) -> str:
        """Runs per row at which this test would tell the rows apart (arl.report.power): for a
        comparison that came out *neither*, what it would take to answer."""
        from arl.report.power import MOST, MOST_TRIALS, POWER, seeds_for_power, trials_for_power

        if self.outcome != "neither":
            return "–"
        if self.test == PROBE_TEST:
            n, most = seeds_for_power(self.a_values, self.b_values, ALPHA, POWER), MOST
        else:
            n, most = trials_for_power(self.a_values[0] / 100, self.b_values[0] / 100, ALPHA, POWER), MOST_TRIALS
        if n is None:
            same = statistics.fmean(self.a_values) == statistics.fmean(self.b_values)
            return "no difference" if same else f"> {most} {self.unit}"
        return f"{n} {self.unit}"

    @property
    def outcome(self) -> str:
        if self.p is None:
            return "no events" if self.ran else "missing"
        if self.p >= ALPHA:
            return "neither"
        a, b = statistics.fmean(self.a_values), statistics.fmean(self.b_values)
        return "for" if (a < b) == self.lower_is_better else "against"

    def line(self) -> str:
        def stat(v):
            if not v:
                return "–"
            sd = statistics.stdev(v) if len(v) > 1 else 0.0
            return f"{statistics.fmean(v):.2f} ± {sd:.2f} (n={len(v)})"

        p = "–" if self.p is None else f"{self.p:.3g}"
        arrow = "lower is better" if self.lower_is_better else "higher is better"
        return (f"| {self.metric} | {self.a} | {stat(self.a_values)} | {self.b} | {stat(self.b_values)} | "
                f"{arrow} | {p} | {self.outcome} | {self.runs_for_power} |")


@dataclass
class Finding:
    key: str
    claim: str
    quote: str
    source: str
    comparisons: list[Comparison] = field(default_factory=list)
    note: str = ""
    fixed_verdict: str | None = None  # a claim that is a count, not a comparison (the ground truth)

    @property
    def verdict(self) -> str:
        if self.fixed_verdict is not None:
            return self.fixed_verdict
        return verdict([c.outcome for c in self.comparisons])


def verdict(outcomes: list[str]) -> str:
    n = outcomes.count("missing")
    if not outcomes or n == len(outcomes):
        return "cannot tell"
    if n:  # the verdict only if no outcome of the missing comparisons could change it
        known = [o for o in outcomes if o != "missing"]
        ends = {_complete_verdict(known + ["for"] * i + ["against"] * j + ["neither"] * (n - i - j))
                for i in range(n + 1) for j in range(n + 1 - i)}
        return ends.pop() if len(ends) == 1 else "cannot tell"
    return _complete_verdict(outcomes)


def _complete_verdict(outcomes: list[str]) -> str:
    n_for, n_against = outcomes.count("for"), outcomes.count("against")
    if n_against == 0 and n_for > 0 and 2 * n_for >= len(outcomes):
        return "holds"
    if n_against > n_for:
        return "does not hold"
    return "cannot tell"


# ---- the tests


def welch_p(a: list[float], b: list[float]) -> float | None:
    """Two-sided Welch t-test p-value; None when either side has fewer than two runs."""
    from scipy import stats

    if len(a) < 2 or len(b) < 2:
        return None
    if statistics.pstdev(a) == 0 and statistics.pstdev(b) == 0:
        return 1.0 if statistics.fmean(a) == statistics.fmean(b) else 0.0
    return float(stats.ttest_ind(a, b, equal_var=False).pvalue)


def fisher_p(k_a: int, n_a: int, k_b: int, n_b: int) -> float | None:
    from scipy import stats

    if n_a == 0 or n_b == 0:
        return None
    return float(stats.fisher_exact([[k_a, n_a - k_a], [k_b, n_b - k_b]]).pvalue)


# ---- reading the runs


def probe_rows(folder: Path, inputs: str = "joint") -> dict[str, list[dict]]:
    """Row label -> the metrics.json of each of its runs (an experiment's probe/ folder)
    whose probe saw ``inputs`` (the paper's ``joint``, or the ``image``-only control)."""
    from arl.report.probes import find_runs

    rows: dict[str, list[dict]] = {}
    if not folder.exists():
        return rows
    for run in find_runs([folder]):
        about = json.loads((run / "probe.json").read_text())
        if about.get("inputs", "joint") == inputs:
            rows.setdefault(about["label"], []).append(json.loads((run / "metrics.json").read_text()))
    return rows


def metric_values(runs: list[dict], metric: str) -> list[float]:
    """One value per run: ``<affordance>.f1`` (x100), ``<affordance>.<regime>`` (MAE in
    degrees) or ``<affordance>.regimes`` (the mean of the regimes that have frames)."""
    name, part = metric.split(".")
    out = []
    for m in runs:
        if name not in m:
            continue
        if part == "f1":
            v = m[name].get("f1")
            v = None if v is None else 100.0 * v
        elif part == "regimes":
            parts = [m[name]["mae_deg"].get(r) for r in REGIMES]
            parts = [x for x in parts if x is not None and not math.isnan(x)]
            v = statistics.fmean(parts) if parts else None
        else:
            v = m[name]["mae_deg"].get(part)
        if v is not None and not math.isnan(v):
            out.append(float(v))
    return out


def drive_rows(folder: Path) -> dict[str, dict[tuple[str, str], dict]]:
    """Row label -> (condition "town weather", traffic) -> results.json (an experiment's drive/ folder)."""
    from arl.drive.report import technique

    rows: dict = {}
    if not folder.exists():
        return rows
    for path in sorted(folder.rglob("results.json")):
        r = json.loads(path.read_text())
        rows.setdefault(technique(r), {})[(f"{r['town']} {r['weather']}", r["traffic"])] = r
    return rows


def _successes(results: list[dict]) -> tuple[int, int]:
    return sum(r["outcomes"]["success"] for r in results), sum(r["episodes"] for r in results)


def _red(results: list[dict]) -> tuple[int, int]:
    return sum(r["red_lights_crossed"] for r in results), sum(r["lights_passed"] for r in results)


# ---- the comparisons


def probe_comparison(rows: dict[str, list[dict]], metric: str, a: str, b: str) -> Comparison:
    av, bv = metric_values(rows.get(a, []), metric), metric_values(rows.get(b, []), metric)
    lower = not metric.endswith(".f1")
    return Comparison(metric, a, b, av, bv, lower, welch_p(av, bv), PROBE_TEST)


def drive_comparison(rows: dict, a: str, b: str, metric: str, select) -> Comparison:
    """``metric``: ``success`` (higher is better) or ``red_light`` (crossed/passed, lower is
    better), over the (condition, traffic) cells that ``select`` keeps."""
    ra = [r for key, r in rows.get(a, {}).items() if select(*key)]
    rb = [r for key, r in rows.get(b, {}).items() if select(*key)]
    count = _successes if metric == "success" else _red
    (ka, na), (kb, nb) = count(ra), count(rb)
    lower = metric == "red_light"
    # the values shown are per-episode (or per-light) rates in %, their test is on the counts
    av = [100.0 * ka / na] if na else []
    bv = [100.0 * kb / nb] if nb else []
    return Comparison(f"{metric} %", a, b, av, bv, lower, fisher_p(ka, na, kb, nb), DRIVE_TEST,
                      ran=bool(ra and rb), unit="episodes" if metric == "success" else "lights")


def towns(rows: dict) -> list[str]:
    """The conditions ("town weather") the drive rows ran in."""
    return sorted({c for row in rows.values() for c, _ in row})


def town_comparison(rows: dict, a: str, b: str, metric: str, town: str) -> Comparison:
    """A driving comparison pooled over one condition's traffic levels (75 episodes a row
    at cpu scale, where one cell of 25 could tell little), named after the condition."""
    cmp = drive_comparison(rows, a, b, metric, lambda c, t: c == town)
    cmp.metric = f"{cmp.metric} {town}"
    return cmp


ACTION = ("forward", "inverse", "bc")


def psi_finding(table1: dict[str, list[dict]]) -> Finding:
    f = Finding("a", "BC, inverse and forward pre-training beat no pre-training and ST-DIM on ψ in the new town",
                "the action-based pre-training is mostly beneficial to help on reliably estimating the vehicle's "
                "relative angle with respect to the road ... ST-DIM ... results on very poorly relative angle "
                "estimations", "Table 1 (linear probes, test in town02)")
    f.comparisons = [probe_comparison(table1, "relative_angle.regimes", a, b)
                     for a in ACTION for b in ("none", "stdim")]
    f.note = "ψ: the mean MAE (degrees) of the left, straight and right regimes of each run."
    return f


def hazard_finding(table1: dict[str, list[dict]]) -> Finding:
    f = Finding("b", "BC and inverse are best on vehicle hazard and red light",
                "the action-based pre-training (Forward/Inverse/BC) outperforms all the other reported "
                "pre-training strategies", "Table 1 (linear probes, test in town02)")
    f.comparisons = [probe_comparison(table1, f"{aff}.f1", a, b) for aff in ("vehicle_hazard", "red_light")
                     for a in ("bc", "inverse") for b in ("none", "stdim", "forward")]
    return f


def expert_finding(table2: dict[str, list[dict]]) -> Finding:
    f = Finding("c", "Expert data beats random data for inverse and forward",
                "there is a lot more benefit for representation learning obtained from the expert action "
                "information than from random action", "Table 2 (20 h of expert against 20 h of random driving)")
    metrics = ("pedestrian_hazard.f1", "vehicle_hazard.f1", "red_light.f1", "relative_angle.regimes")
    f.comparisons = [probe_comparison(table2, m, a, f"{a} random") for a in ("inverse", "forward") for m in metrics]
    return f


def bc_driving_finding(supp: dict) -> Finding:
    f = Finding("d", "BC pre-training with affordances drives better than BC end to end, above all at red lights",
                "our model (BC pre-training) is able to greatly outperform the end-to-end driving results (BC "
                "driving). This difference is expressive [...] on red traffic lights",
                "Supplementary: BC driving against BC pre-training")
    conds = sorted({key for row in supp.values() for key in row})
    f.comparisons = [drive_comparison(supp, "bc", "bc end_to_end", "success", lambda c, t, k=key: (c, t) == k)
                     for key in conds]
    for cmp, key in zip(f.comparisons, conds):
        cmp.metric = f"{cmp.metric} {' '.join(key)}"
    f.comparisons += [town_comparison(supp, "bc", "bc end_to_end", "red_light", town) for town in towns(supp)]
    return f


def table4_recipe():
    """Table 4's rows and conditions as its recipe gives them: the findings judge the
    table the experiment makes, so a row it has not run yet is missing, not absent."""
    from omegaconf import OmegaConf

    from arl.config import conf_dir

    return OmegaConf.load(Path(conf_dir()) / "recipe" / "table4_data_ablation.yaml")


def data_amount_finding(table4: dict, recipe=None) -> Finding:
    """Per labelled set and condition, each amount of pre-training data against every
    smaller one (the recipe lists its rows from the least data to the most): a correlation
    between the data and the driving shows as more data driving better at every step,
    not only at the two ends."""
    from arl.experiment.stages import labelled_row, labels_name

    recipe = recipe or table4_recipe()
    f = Finding("e", "More pre-training data drives better, most in the new town",
                "We observe a clear correlation between performance improvement and the quantity of action-based "
                "supervised data", "Table 4 (BC pre-training data against labelled data)")
    amounts = [str(row.label) for row in recipe.pretrain]
    conditions = [f"{c.town} {c.weather}" for c in recipe.drive.conditions]
    gains = []
    for labels in recipe.labelled.labels:
        named = labels_name(labels)
        for town in conditions:
            for more in range(len(amounts) - 1, 0, -1):
                for less in range(more):
                    cmp = town_comparison(table4, labelled_row(labels, amounts[more]),
                                          labelled_row(labels, amounts[less]), "success", town)
                    cmp.metric += f" ({named})"
                    f.comparisons.append(cmp)
                    if more == len(amounts) - 1 and less == 0 and cmp.a_values and cmp.b_values:
                        gains.append((town, named, cmp.a_values[0] - cmp.b_values[0]))
    if gains:
        f.note = (f"Gain of {amounts[-1]} over {amounts[0]} (success points): "
                  + "; ".join(f"{town} with {lab}: {g:+.1f}" for town, lab, g in gains) + ".")
    return f


def ground_truth_finding(results: list[dict]) -> Finding:
    dense = [r for r in results if r["town"] == "town01" and r["traffic"] == "dense"]
    k, n = _successes(dense)
    f = Finding("f", "Ground-truth affordances with the PID drive town01 dense without failure",
                "tune with ground-truth affordances until Town 1 dense traffic drives without a failure "
                "(the paper's rule for its controller)", "the ground-truth benchmark")
    f.fixed_verdict = "cannot tell" if n == 0 else ("holds" if k == n else "does not hold")
    f.note = f"town01 dense: {k} of {n} episodes succeeded." if n else "no town01 dense run found."
    return f


def driving_finding(table3: dict) -> Finding:
    """Success per town as in (g); ImageNet only where the scale has that row (the cpu
    encoder has no ImageNet weights, so its recipe leaves it out)."""
    f = Finding("h", "Inverse and BC drive best, above all in the new town",
                "we see that Inverse model and BC are the best representation learning strategies to pre-train "
                "the encoder, specially in new town. Both models also clearly outperform the constrastive-based "
                "baseline (ST-DIM) in new town", "Table 3 (driving after fine-tuning with 10 % labels)")
    others = [b for b in ("none", "imagenet", "stdim", "forward") if b != "imagenet" or b in table3]
    f.comparisons = [town_comparison(table3, a, b, "success", town) for town in towns(table3)
                     for a in ("bc", "inverse") for b in others]
    return f


PEERS = ("aco", "ego_motion")


def peers_finding(table1: dict[str, list[dict]], table3: dict) -> Finding | None:
    """Linear probes per metric (Table 1) and driving per town (Table 3): success pooled over
    the town's traffic levels and red lights crossed out of those passed."""
    if not any(p in table1 or p in table3 for p in PEERS):
        return None
    f = Finding("g", "The later peers (ACO, PPGeo-style ego-motion) beat BC and inverse",
                "ACO and PPGeo each report beating earlier pre-training on their own benchmarks",
                "Table 1 and Table 3 with the arl-peers rows (contrib/arl-peers)")
    metrics = ("vehicle_hazard.f1", "red_light.f1", "relative_angle.regimes")
    f.comparisons = [probe_comparison(table1, m, a, b) for a in PEERS if a in table1
                     for b in ("bc", "inverse") for m in metrics]
    f.comparisons += [town_comparison(table3, a, b, metric, town) for a in PEERS if a in table3
                      for b in ("bc", "inverse") for metric in ("success", "red_light") for town in towns(table3)]
    return f


# ---- the page


# the experiments the claims read, and the stage of each whose runs they test
EXPERIMENTS = {"table1_linear_probe": "probe", "table2_random_vs_expert": "probe",
               "supp_bc_driving_vs_pretraining": "drive", "table4_data_ablation": "drive",
               "table3_driving": "drive"}


def borrowed_row(spec: str) -> tuple[str, str, Path]:
    """``EXPERIMENT:LABEL=FOLDER`` -> (experiment, label, folder): a row of EXPERIMENT that
    another experiment ran with the same commands (Table 4's "five hours labels, 50 h data"
    is Table 3's BC row), read from FOLDER under EXPERIMENT's name for it."""
    from arl.config import ConfigError

    name, sep, rest = spec.partition(":")
    label, eq, folder = rest.partition("=")
    if not (sep and eq and label.strip() and folder.strip()):
        raise ConfigError(f"--row {spec!r}: expected EXPERIMENT:LABEL=FOLDER")
    if name not in EXPERIMENTS:
        raise ConfigError(f"--row {spec!r}: unknown experiment {name!r}; the claims read {', '.join(EXPERIMENTS)}")
    return name, label.strip(), Path(folder.strip())


def _rows(folder: Path, stage: str) -> dict:
    return probe_rows(folder) if stage == "probe" else drive_rows(folder)


def _borrow(rows: dict, label: str, folder: Path, stage: str) -> None:
    """``rows[label]``: the one row whose runs ``folder`` holds."""
    found = _rows(folder, stage)
    if len(found) != 1:
        what = f"the rows {', '.join(map(repr, found))}" if found else f"no {stage} runs"
        raise FileNotFoundError(f"{folder}: one row's {stage} runs expected for {label!r}, found {what}")
    rows[label] = next(iter(found.values()))


def findings(experiments: Path, scale: str, ground_truth: Path | None,
             borrowed: list[tuple[str, str, Path]] = ()) -> list[Finding]:
    tables = {name: _rows(Path(experiments) / f"{name}_{scale}" / stage, stage) for name, stage in EXPERIMENTS.items()}
    for name, label, folder in borrowed:
        _borrow(tables[name], label, folder, EXPERIMENTS[name])
    table1, table3 = tables["table1_linear_probe"], tables["table3_driving"]
    out = [psi_finding(table1), hazard_finding(table1), expert_finding(tables["table2_random_vs_expert"]),
           bc_driving_finding(tables["supp_bc_driving_vs_pretraining"]),
           data_amount_finding(tables["table4_data_ablation"])]
    gt = [json.loads(p.read_text()) for p in sorted(Path(ground_truth).rglob("results.json"))] if ground_truth else []
    out.append(ground_truth_finding(gt))
    peers = peers_finding(table1, table3)
    return out + ([peers] if peers else []) + [driving_finding(table3)]


def sources(experiments: Path, ground_truth: Path | None, borrowed: list[tuple[str, str, Path]] = ()) -> str:
    """Where the page's runs are, so that the page says what made it."""
    text = f"Runs: the experiment folders under `{experiments}`"
    text += f", the ground truth in `{ground_truth}`" if ground_truth else ", no ground-truth run"
    if borrowed:
        text += "; rows run by another experiment: " + "; ".join(
            f"{name}'s \"{label}\" from `{folder}`" for name, label, folder in borrowed)
    return text + "."


def to_markdown(items: list[Finding], scale: str, source: str = "") -> str:
    lines = [f"# The paper's findings on ARL-Town, {scale} scale", "",
             "Written by `arl findings` from the run folders (see arl/report/findings.py for the rule): a",
             "comparison counts for a claim when it is significant in the claim's direction; a claim holds",
             "when at least half of its comparisons are for it and none against it, does not hold when more",
             "are against it than for it, and otherwise the runs cannot tell; a claim with comparisons the",
             "runs cannot make yet (missing: a row not run, or with fewer than two runs) cannot tell, unless",
             "every outcome they could have gives the same verdict; a",
             "driving comparison where a row that ran never met the event counted (no events: a car that",
             "never moved passes no light) counts as neither. The last column, for a comparison that came",
             "out neither, is a planning figure (arl/report/power.py): the runs per row (pre-training seeds,",
             "or episodes and lights passed) at which its test would tell the rows apart with 80 % power,",
             "taking the observed means and spreads as the truth; rough (the observed difference is itself",
             "noisy), but it says what answering a \"cannot tell\" would cost.", ""]
    lines += [source, ""] if source else []
    lines += ["| | claim | verdict |", "|---|---|---|"]
    lines += [f"| ({f.key}) | {f.claim} | **{f.verdict}** |" for f in items]
    for f in items:
        lines += ["", f"## ({f.key}) {f.claim}: {f.verdict}", "", f"> {f.quote}", "", f"From {f.source}."]
        if f.comparisons:
            tests = dict.fromkeys(c.test for c in f.comparisons)  # in the order the table meets them
            lines += [f"Test: {'; '.join(tests)}.", "",
                      "| metric | row | mean ± std | against | mean ± std | | p | outcome | runs for 80 % power |",
                      "|---|---|---|---|---|---|---|---|---|"]
            lines += [c.line() for c in f.comparisons]
            missing = sum(c.outcome == "missing" for c in f.comparisons)
            if missing:
                wait = ("the verdict waits for their runs" if f.verdict == "cannot tell"
                        else "no outcome of theirs could change the verdict")
                lines += ["", f"{missing} of {len(f.comparisons)} comparisons missing: {wait}."]
            empty = [c for c in f.comparisons if c.outcome == "no events"]
            if empty:
                lines += ["", f"{len(empty)} of {len(f.comparisons)} comparisons with no events (a row ran but "
                          f"never met what is counted: {', '.join(f'{c.metric} {c.a} vs {c.b}' for c in empty)}): "
                          "counted as neither."]
        if f.note:
            lines += ["", f.note]
    return "\n".join(lines) + "\n"


def write(experiments: Path, scale: str, out: Path, ground_truth: Path | None = None,
          borrowed: list[tuple[str, str, Path]] = ()) -> str:
    text = to_markdown(findings(experiments, scale, ground_truth, borrowed), scale,
                       sources(experiments, ground_truth, borrowed))
    Path(out).write_text(text)
    return text
