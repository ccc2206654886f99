"""The statistics behind findings.md: each comparison's test, Holm's correction over the
comparisons of one claim, and the rule that turns their outcomes into the claim's verdict.

Each test is chosen for how its rows were made:

- probe rows are independent pre-training seeds, one probe each: Welch's t over the seeds;
- driving rows all drive the same episodes (route, weather and episode seed, at every
  traffic level), so two rows are compared episode by episode. Success: McNemar's test on
  the discordant episodes (one row succeeded, the other did not), summed over the
  (pre-training seed, traffic level) cells: with each pair its own stratum the
  Cochran-Mantel-Haenszel statistic is McNemar's on the pooled discordant counts (Agresti,
  Categorical Data Analysis), so the sum is the stratified test. Its p is the mid-p of the
  exact conditional test, which the exact test's conservatism at a handful of discordant
  episodes makes the better choice (Fagerland, Lydersen & Laake 2013, BMC Med. Res.
  Methodol. 13:91). Where no episode is discordant (two cars that never arrive), route
  completion orders them: Wilcoxon's signed-rank test over the same episodes. Red lights
  are not paired (a car that drives further passes more), so their crossed-of-passed
  counts are compared per (seed, traffic) stratum by the Cochran-Mantel-Haenszel test;
- more or less pre-training data: the Cochran-Armitage test for a trend in success across
  the ordered amounts.

The paired tests are conditional on the encoders driven: they ask whether these encoders
drive the same episodes differently, and the spread over pre-training seeds shows beside
them as mean ± std (three seeds are too few to estimate a seed effect of a mixed model).
"""

from __future__ import annotations

import math
from typing import NamedTuple

ALPHA = 0.05

# each test as findings.md names it, by the name a comparison gives (arl.report.claims)
TESTS = {"Welch": "Welch's t over pre-training seeds",
         "McNemar": "McNemar's mid-p over the episodes both rows drove, pooled over traffic levels and seeds",
         "Wilcoxon": "Wilcoxon's signed-rank test of route completion over those episodes, where none is "
                     "discordant",
         "CMH": "Cochran-Mantel-Haenszel over (seed, traffic) strata of red lights crossed of those passed",
         "trend": "Cochran-Armitage trend test over the amounts of data, in their order"}


class Tested(NamedTuple):
    """A test's signed statistic (> 0 where the first sample is the larger, its sign the
    side the difference falls on) and its two-sided p-value."""

    statistic: float
    p: float


def welch(a: list[float], b: list[float]) -> Tested | None:
    """Welch's t over two samples of at least two; None where neither has any spread, where
    t is undefined (reported as "no spread": a p of 0 would claim a certainty three seeds
    cannot give)."""
    import statistics

    from scipy import stats

    if statistics.pstdev(a) == 0 and statistics.pstdev(b) == 0:
        return None
    t = stats.ttest_ind(a, b, equal_var=False)
    return Tested(float(t.statistic), float(t.pvalue))


def mcnemar(b: int, c: int) -> Tested | None:
    """``b`` pairs where only the first row met the event, ``c`` where only the second.
    The statistic is McNemar's z, (b - c) / sqrt(b + c) (its square the usual chi-square);
    p is the mid-p of the exact conditional (binomial) test, as Fagerland et al. define it.
    None without a discordant pair: the pairs say nothing about a difference."""
    from scipy import stats

    n, k = b + c, min(b, c)
    if n == 0:
        return None
    point = stats.binom.pmf(k, n, 0.5)
    p = 1 - point / 2 if b == c else 2 * stats.binom.cdf(k, n, 0.5) - point
    return Tested((b - c) / math.sqrt(n), float(p))


def signed_rank(d: list[float]) -> Tested | None:
    """Wilcoxon's signed-rank test of paired differences ``d`` (scipy's: exact for small
    samples without ties, the normal approximation otherwise; zero differences dropped, as
    Wilcoxon did). The statistic is W+ - W-, the signed rank sum. None where every pair ties."""
    from scipy import stats

    d = [x for x in d if x != 0]
    if not d:
        return None
    ranks = stats.rankdata([abs(x) for x in d])
    return Tested(float(sum(r if x > 0 else -r for x, r in zip(d, ranks))), float(stats.wilcoxon(d).pvalue))


def cmh(strata: list[tuple[int, int, int, int]]) -> Tested | None:
    """The Cochran-Mantel-Haenszel test of two rows' rates over strata of
    ``(events_a, trials_a, events_b, trials_b)``, with Mantel and Haenszel's continuity
    correction (R's ``mantelhaen.test`` default). The statistic is the square root of the
    chi-square, signed as the first row's excess of events. None where no stratum can
    tell the rows apart (every stratum without trials on a side, or without both outcomes)."""
    from scipy import stats

    excess = var = 0.0
    for ka, na, kb, nb in strata:
        n, k = na + nb, ka + kb
        if n < 2:
            continue
        excess += ka - na * k / n
        var += na * nb * k * (n - k) / (n * n * (n - 1))
    if var == 0:
        return None
    x2 = max(0.0, abs(excess) - 0.5) ** 2 / var
    return Tested(math.copysign(math.sqrt(x2), excess), float(stats.chi2.sf(x2, 1)))


def trend(events: list[int], trials: list[int], scores: list[float]) -> Tested | None:
    """The Cochran-Armitage test for a linear trend of the event rate in ``scores`` (one
    group per score), without a continuity correction. The statistic is z, > 0 where the
    rate rises with the score. None where no group, or every trial, met the event."""
    from scipy import stats

    total = sum(trials)
    rate = sum(events) / total if total else 0.0
    if rate in (0.0, 1.0):
        return None
    mean = sum(n * x for n, x in zip(trials, scores)) / total
    t = sum(k * (x - mean) for k, x in zip(events, scores))
    var = rate * (1 - rate) * sum(n * (x - mean) ** 2 for n, x in zip(trials, scores))
    z = t / math.sqrt(var)
    return Tested(z, float(2 * stats.norm.sf(abs(z))))


def holm(p: list[float]) -> list[float]:
    """Holm's step-down adjusted p-values (Holm 1979): the i-th smallest times the number of
    hypotheses not yet rejected, kept monotone. It holds the chance of any false "for" or
    "against" among a claim's comparisons at alpha, without Bonferroni's loss of power."""
    m, out, running = len(p), [0.0] * len(p), 0.0
    for rank, i in enumerate(sorted(range(len(p)), key=p.__getitem__)):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out


# ---- a claim's outcomes and verdict

# An entry is a comparison as the rule sees it: ``(p, side)``, its p-value and the side
# ("for" or "against" the claim) its difference falls on; or, where it has no test, why:
# "missing" (a row not run yet), "no events" (the rows never met what it counts) or
# "no spread" (no probe row varies over its seeds).


def adjusted(entries: list) -> list[float | None]:
    """Each entry's Holm-adjusted p (None where it has no test). Missing comparisons are in
    the family at p = 1: the tests the runs have so far are corrected for all the claim
    will make."""
    tested = [i for i, e in enumerate(entries) if isinstance(e, tuple) or e == "missing"]
    out: list[float | None] = [None] * len(entries)
    for i, q in zip(tested, holm([entries[i][0] if isinstance(entries[i], tuple) else 1.0 for i in tested])):
        out[i] = q
    return out


def outcomes(entries: list, alpha: float = ALPHA) -> list[str]:
    """for / against (corrected p below ``alpha``, by its side), neither, or the reason the
    entry has no test."""
    return [e if not isinstance(e, tuple) else (e[1] if q < alpha else "neither")
            for e, q in zip(entries, adjusted(entries))]


def verdict(entries: list, alpha: float = ALPHA) -> str:
    """The claim's verdict by ``rule``; "cannot tell" while a comparison is missing, since
    under a symmetric rule a missing one could always come out the other way."""
    return "cannot tell" if "missing" in entries else rule(outcomes(entries, alpha))


def rule(outcomes: list[str]) -> str:
    """Symmetric: **holds** when at least half of the counted comparisons are for the claim
    and none against, **does not hold** when at least half are against and none for,
    otherwise **cannot tell**. "no events" comparisons are not counted (the rows met nothing
    to compare); "no spread" ones are, as neither."""
    counted = [o for o in outcomes if o != "no events"]
    n_for, n_against = counted.count("for"), counted.count("against")
    if n_for and not n_against and 2 * n_for >= len(counted):
        return "holds"
    if n_against and not n_for and 2 * n_against >= len(counted):
        return "does not hold"
    return "cannot tell"


# the tests, the correction and the rule above, as findings.md states them once at its top
RULE = """\
Written by `arl findings` from the run folders; the tests, the correction and the rule are
`arl/report/stats.py`'s. Each claim is a set of comparisons of two rows, each by the test
that fits how the rows were made (the tests below). A claim's p-values are corrected
together by Holm's step-down method; a comparison whose corrected p is below 0.05 is *for*
the claim or *against* it by the side its difference falls on, else *neither*. A comparison
has *no events* where its two rows never met what it counts (no light passed; no success
and the same route completion in every episode) and leaves the claim's denominator; *no
spread* where neither probe row varies over its seeds (Welch's t is undefined, not p = 0)
and counts as neither; *missing* where the runs cannot make it yet (a row not run, or a
probe row with fewer than two seeds). A claim **holds** when at least half of its counted
comparisons are for it and none against, **does not hold** when at least half are against
it and none for, and otherwise the runs **cannot tell**, as it does while a comparison is
missing (it could come out either way; until it runs it is in Holm's family at p = 1).

Tests: probe rows (one per pre-training seed): Welch's t over the seeds. Driving rows drive
the same episodes (route, weather, episode seed at each traffic level), pre-training seed
by seed: success by McNemar's test (the mid-p of the exact test) on the episodes one row
succeeded in and the other did not, summed over the (seed, traffic) strata; where no
episode is discordant, route completion by Wilcoxon's signed-rank test over the same
episodes; red lights crossed of those passed by the Cochran-Mantel-Haenszel test over the
(seed, traffic) strata; (e) the Cochran-Armitage trend test over the amounts of data in
their order. Values are mean ± std over pre-training seeds (n: seeds).

The last column, for a comparison that came out neither, is a planning figure
(arl/report/power.py): the runs per row (pre-training seeds, or episodes and lights passed)
at which its test would tell the rows apart with 80 % power, taking the observed rates and
spreads as the truth; rough (the observed difference is itself noisy), but it says what
answering a "cannot tell" would cost.
"""
