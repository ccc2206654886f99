"""The claims findings.md tests: each a set of comparisons of two rows, built from the
claim as its recipe declares it (``claims:`` in conf/recipe/*.yaml, typed by
``arl.schema.experiment.Claim``), so that a recipe of any package brings its own claims.

A declared comparison set (``compare:``) names its rows, what they are compared against,
the metrics and, for driving rows, whether a condition's traffic levels are pooled; the
test follows from how the rows were made (``arl.report.stats``). The readers of the run
folders and the page are ``arl.report.findings``'.
"""

from __future__ import annotations

import itertools
import math
import statistics
from dataclasses import dataclass, field
from typing import Callable

from arl.config import ConfigError
from arl.report import power, stats
from arl.report.power import needed
from arl.report.probes import labelled_row, labels_name
from arl.report.stats import ALPHA, Tested

REGIMES = ("left", "straight", "right")
DRIVE_METRICS = ("success", "red_light")
LOOPS = ("rows", "against", "metrics", "conditions")  # a comparison set's loops, in their default nesting


@dataclass
class Comparison:
    """``a`` against ``b`` on one metric; the claim says ``a`` is the better. The values are
    one per pre-training seed (for driving, a rate in % over the episodes or lights)."""

    metric: str
    a: str
    b: str
    a_values: list[float]
    b_values: list[float]
    lower_is_better: bool
    test: str  # a key of arl.report.stats.TESTS
    tested: Tested | None = None
    state: str = "tested"  # else why there is no test: missing, no events or no spread
    # the runs per row for 80 % power (arl.report.power), asked only of those that come out neither
    power: Callable[[], str] = field(default=lambda: "–", repr=False)

    @property
    def entry(self):
        """The comparison as arl.report.stats' rule reads it."""
        if self.tested is None:
            return self.state
        return self.tested.p, "for" if (self.tested.statistic < 0) == self.lower_is_better else "against"

    def line(self, outcome: str, adjusted: float | None) -> str:
        def stat(v):
            if not v:
                return "–"
            sd = statistics.stdev(v) if len(v) > 1 else 0.0
            return f"{statistics.fmean(v):.2f} ± {sd:.2f} (n={len(v)})"

        def p(x):
            return "–" if x is None else f"{x:.3g}"

        arrow = "lower is better" if self.lower_is_better else "higher is better"
        test = self.test if self.tested else "–"
        return (f"| {self.metric} | {self.a} | {stat(self.a_values)} | {self.b} | {stat(self.b_values)} | "
                f"{arrow} | {test} | {p(self.tested and self.tested.p)} | {p(adjusted)} | {outcome} | "
                f"{self.power() if outcome == 'neither' else '–'} |")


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
        return stats.verdict([c.entry for c in self.comparisons])

    def outcomes(self) -> list[tuple[str, float | None]]:
        """Each comparison's outcome and Holm-adjusted p over the claim's comparisons."""
        entries = [c.entry for c in self.comparisons]
        return list(zip(stats.outcomes(entries), stats.adjusted(entries)))


# ---- the values compared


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


def successes(results: list[dict]) -> tuple[int, int]:
    return sum(r["outcomes"]["success"] for r in results), sum(r["episodes"] for r in results)


def _red(results: list[dict]) -> tuple[int, int]:
    return sum(r["red_lights_crossed"] for r in results), sum(r["lights_passed"] for r in results)


def per_seed(cells: dict, count) -> list[float]:
    """One rate in % per seed over the cells it drove (none for a seed that ``count`` finds
    no trial in: a car that passed no light)."""
    by_seed: dict[int, list[dict]] = {}
    for (*_, seed), run in sorted(cells.items(), key=lambda kv: kv[0][-1]):
        by_seed.setdefault(seed, []).append(run.result)
    rates = [count(results) for results in by_seed.values()]
    return [100.0 * k / n for k, n in rates if n]


# ---- the comparisons


def probe_comparison(rows: dict[str, list[dict]], metric: str, a: str, b: str) -> Comparison:
    av, bv = metric_values(rows.get(a, []), metric), metric_values(rows.get(b, []), metric)
    cmp = Comparison(metric, a, b, av, bv, not metric.endswith(".f1"), "Welch")
    if len(av) < 2 or len(bv) < 2:
        cmp.state = "missing"
        return cmp
    cmp.tested = stats.welch(av, bv)
    cmp.state = "tested" if cmp.tested else "no spread"
    cmp.power = lambda: needed(power.seeds_for_power(av, bv, ALPHA, power.POWER), "seeds", power.MOST,
                               statistics.fmean(av) == statistics.fmean(bv))
    return cmp


def drive_comparison(rows: dict, a: str, b: str, metric: str, select) -> Comparison:
    """``metric``: ``success`` (higher is better) or ``red_light`` (crossed/passed, lower is
    better), over the (condition, traffic) cells that ``select`` keeps, each of a seed of
    ``a`` with the same seed of ``b``."""
    ra = {key: r for key, r in rows.get(a, {}).items() if select(*key[:2])}
    rb = {key: r for key, r in rows.get(b, {}).items() if select(*key[:2])}
    common = sorted(ra.keys() & rb.keys())
    success = metric == "success"
    count = successes if success else _red
    cmp = Comparison(f"{metric} %", a, b, per_seed(ra, count), per_seed(rb, count), not success,
                     "McNemar" if success else "CMH", state="tested" if common else "missing")
    if not common:
        return cmp
    if success:
        pairs = [(ra[k].episodes[e], rb[k].episodes[e]) for k in common for e in ra[k].episodes.keys() & rb[k].episodes]
        won = [(x["outcome"] == "success", y["outcome"] == "success") for x, y in pairs]
        only_a, only_b = sum(x and not y for x, y in won), sum(y and not x for x, y in won)
        cmp.tested = stats.mcnemar(only_a, only_b)
        cmp.power = lambda: needed(power.pairs_for_power(only_a / len(pairs), only_b / len(pairs), ALPHA),
                                   "episodes", power.MOST_TRIALS, only_a == only_b)
        if cmp.tested is None:  # no episode tells them apart: how far each car drove still may
            d = [float(x["completion"]) - float(y["completion"]) for x, y in pairs]
            cmp.test, cmp.tested = "Wilcoxon", stats.signed_rank(d)
            cmp.power = lambda: needed(power.signed_rank_pairs_for_power(d, ALPHA), "episodes", power.MOST_TRIALS,
                                       not any(d))
    else:
        strata = [(*_red([ra[k].result]), *_red([rb[k].result])) for k in common]
        cmp.tested = stats.cmh(strata)
        (ka, na), (kb, nb) = _red([ra[k].result for k in common]), _red([rb[k].result for k in common])
        cmp.power = lambda: needed(power.trials_for_power(ka / na, kb / nb, ALPHA), "lights", power.MOST_TRIALS,
                                   ka * nb == kb * na)
    cmp.state = "tested" if cmp.tested else "no events"
    return cmp


def towns(rows: dict) -> list[str]:
    """The conditions ("town weather") the drive rows ran in."""
    return sorted({c for row in rows.values() for c, *_ in row})


def cells(rows: dict) -> list[tuple[str, str]]:
    """The (condition, traffic) cells the drive rows ran in."""
    return sorted({(c, t) for row in rows.values() for c, t, _ in row})


def town_comparison(rows: dict, a: str, b: str, metric: str, town: str) -> Comparison:
    """A driving comparison over one condition's traffic levels (75 episodes a row and seed
    at cpu scale, where one cell of 25 could tell little), named after the condition."""
    cmp = drive_comparison(rows, a, b, metric, lambda c, t: c == town)
    cmp.metric = f"{cmp.metric} {town}"
    return cmp


def cell_comparison(rows: dict, a: str, b: str, metric: str, cell: tuple[str, str]) -> Comparison:
    """A driving comparison in one (condition, traffic) cell, named after it."""
    cmp = drive_comparison(rows, a, b, metric, lambda c, t: (c, t) == cell)
    cmp.metric = f"{cmp.metric} {' '.join(cell)}"
    return cmp


def trend_comparison(rows: dict, labels: list[str], town: str) -> Comparison:
    """Success in ``town`` over rows ``labels`` (from the least data to the most) as one
    Cochran-Armitage test, the amounts scored by their order: a trend in the data, not
    a difference of each pair. The rows drive the same episodes, which the test does not
    use: episodes that every row finds hard or easy only widen its spread."""
    found = [{k: r for k, r in rows.get(label, {}).items() if k[0] == town} for label in labels]
    counts = [successes([r.result for r in c.values()]) for c in found]
    cmp = Comparison(f"success % {town}, trend over {len(labels)} amounts", labels[-1], labels[0],
                     per_seed(found[-1], successes), per_seed(found[0], successes), False, "trend")
    if not all(found):
        cmp.state = "missing"
        return cmp
    cmp.metric += f" ({' → '.join(f'{100 * k / n:.1f}' for k, n in counts)})"
    scores = list(range(len(labels)))
    cmp.tested = stats.trend([k for k, _ in counts], [n for _, n in counts], scores)
    cmp.state = "tested" if cmp.tested else "no events"
    rates = [k / n for k, n in counts]
    cmp.power = lambda: needed(power.trend_trials_for_power(rates, scores, ALPHA), "episodes per amount",
                               power.MOST_TRIALS, len(set(rates)) == 1)
    return cmp


# ---- a declared claim


@dataclass
class Runs:
    """One recipe's runs as the claims read them: its config and its rows (label -> the
    metrics of its probe runs, or (condition, traffic, seed) -> its drive run)."""

    recipe: object  # the recipe's composed config
    stage: str  # probe or drive
    rows: dict


def stage_of(recipe) -> str:
    """Whose runs a recipe's table is made of: the driving stage's where it drives."""
    return "drive" if recipe.get("drive") else "probe"


def recipes_read(claims, name: str) -> list[str]:
    """The recipes whose runs the claims declared in recipe ``name`` compare."""
    return list(dict.fromkeys(str(g.recipe or name) for c in claims for g in (c.compare or [])))


def check(claim, where: str, name: str, recipes: dict) -> None:
    """What the schema's types cannot say about a claim declared in recipe ``name`` (of
    ``recipes``, name -> config), as one line naming the key."""
    if (claim.compare is None) == (claim.all_succeed is None):
        raise ConfigError(f"{where}: give one of compare (a list of comparison sets) or all_succeed")
    for j, group in enumerate(claim.compare or []):
        at = f"{where}.compare[{j}]"
        if (group.recipe or name) not in recipes:
            raise ConfigError(f"{at}.recipe: unknown recipe {group.recipe!r}; the recipes are {', '.join(recipes)}")
        stage = stage_of(recipes[group.recipe or name])
        for loop in group.order or []:
            if loop not in LOOPS:
                raise ConfigError(f"{at}.order: unknown loop {loop!r}; the loops are {', '.join(LOOPS)}")
        if group.trend and stage != "drive":
            raise ConfigError(f"{at}.trend: a trend is of driving rows; recipe {group.recipe or name} has probe rows")
        if group.trend and (group.against or list(group.metrics) != ["success"]):
            raise ConfigError(f"{at}: a trend compares its rows in their order on success: "
                              "no against, metrics: [success]")
        if not group.trend and not group.against:
            raise ConfigError(f"{at}.against: is not set; give the rows the claim's rows are compared against")
        for m in group.metrics:
            if stage == "drive" and m not in DRIVE_METRICS:
                raise ConfigError(f"{at}.metrics: {m!r} is no driving metric; one of {', '.join(DRIVE_METRICS)}")
            if stage == "probe" and m.count(".") != 1:
                raise ConfigError(f"{at}.metrics: {m!r} is no probe metric; <affordance>.f1, "
                                  "<affordance>.<regime> or <affordance>.regimes")


def _conditions(group, runs: Runs) -> list:
    if runs.stage == "probe":
        return [None]
    if group.conditions == "recipe":
        conds = [f"{c.town} {c.weather}" for c in runs.recipe.drive.conditions]
        if group.per == "cell":
            return [(c, str(t)) for c in conds for t in runs.recipe.drive.traffic]
        return conds
    return cells(runs.rows) if group.per == "cell" else towns(runs.rows)


def _labelled_sets(recipe) -> list[str | None]:
    """The recipe's labelled sets where it has several (its rows are named per set:
    "half hour labels, 20 h data"), else one unnamed set."""
    labels = (recipe.get("labelled") or {}).get("labels")
    if labels is None or isinstance(labels, str) or len(labels) < 2:
        return [None]
    return [str(x) for x in labels]


def _compare(group, runs: Runs, a: str, b: str, metric: str, cond) -> Comparison:
    if runs.stage == "probe":
        return probe_comparison(runs.rows, metric, a, b)
    if group.per == "cell":
        return cell_comparison(runs.rows, a, b, metric, cond)
    return town_comparison(runs.rows, a, b, metric, cond)


def comparisons(group, runs: Runs) -> tuple[list[Comparison], int]:
    """The comparisons of one declared set, and how many it left out because an optional
    row was not run. In a recipe with several labelled sets there is one set of
    comparisons per labelled set (outermost), its metric naming the set."""
    rows = [str(r) for r in (group.rows if group.rows is not None else [p.label for p in runs.recipe.pretrain])]
    optional = {str(r) for r in group.optional or []}
    out, dropped = [], 0
    for labels in _labelled_sets(runs.recipe):
        named = (lambda r, s=labels: labelled_row(s, r)) if labels else (lambda r: r)
        conditions = _conditions(group, runs)
        found = []
        if group.trend:
            found = [trend_comparison(runs.rows, [named(r) for r in rows], cond) for cond in conditions]
        else:
            order = [*(group.order or []), *(loop for loop in LOOPS if loop not in (group.order or []))]
            values = {"rows": rows, "against": [str(b) for b in group.against],
                      "metrics": [str(m) for m in group.metrics], "conditions": conditions}
            for combo in itertools.product(*(values[loop] for loop in order)):
                at = dict(zip(order, combo))
                a, b = at["rows"], at["against"].replace("{row}", at["rows"])
                if any(r in optional and named(r) not in runs.rows for r in (a, b)):
                    dropped += 1
                    continue
                found.append(_compare(group, runs, named(a), named(b), at["metrics"], at["conditions"]))
        for cmp in found:
            cmp.metric += f" with {labels_name(labels)}" if labels else ""
        out += found
    return out, dropped


def ground_truth_finding(claim, results: list[dict]) -> Finding:
    """Every episode of the ground-truth runs in the claim's cell succeeded, or not."""
    cell = claim.all_succeed
    runs = [r for r in results if r["town"] == cell.town and r["traffic"] == cell.traffic]
    k, n = successes(runs)
    f = Finding(claim.key, claim.claim, claim.quote, claim.source)
    f.fixed_verdict = "cannot tell" if n == 0 else ("holds" if k == n else "does not hold")
    where = f"{cell.town} {cell.traffic}"
    f.note = f"{where}: {k} of {n} episodes succeeded." if n else f"no {where} run found."
    return f


def finding(claim, runs: dict[str, Runs], name: str, ground_truth: list[dict]) -> Finding | None:
    """The claim declared in recipe ``name`` tested on ``runs`` (recipe -> its runs); None
    where every comparison it declares is of an optional row that was not run."""
    if claim.all_succeed is not None:
        return ground_truth_finding(claim, ground_truth)
    f = Finding(str(claim.key), str(claim.claim), str(claim.quote), str(claim.source), note=str(claim.note or ""))
    dropped = 0
    for group in claim.compare:
        found, left_out = comparisons(group, runs[str(group.recipe or name)])
        f.comparisons += found
        dropped += left_out
        if group.trend and any(c.state != "missing" for c in found):
            recipe = runs[str(group.recipe or name)].recipe
            rows = group.rows if group.rows is not None else [p.label for p in recipe.pretrain]
            f.note = " ".join(filter(None, [f.note, f"Each trend's success % from {rows[0]} to {rows[-1]} in "
                                                    "brackets."]))
    return None if dropped and not f.comparisons else f
