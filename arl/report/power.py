"""How many runs a comparison would need to tell its two rows apart.

A comparison that comes out *neither* may be a real difference hidden by too few runs or
no difference at all; the verdict cannot say which. Taking the observed means and spreads
as the truth, these give the smallest number of runs per row at which the comparison's own
test would reject with probability ``POWER`` at ``ALPHA``: what a "cannot tell" would cost
to answer. It is a planning figure, not evidence (the observed difference of 3 runs is
itself noisy, so the figure is rough, and small differences need many runs by it).

- Welch t-test over pre-training seeds: the exact power of the test for ``n`` seeds per
  row, from the noncentral t distribution with the Welch-Satterthwaite degrees of freedom.
- red lights crossed of those passed (the Cochran-Mantel-Haenszel test over strata): the
  normal approximation for two proportions with Fleiss' continuity correction, pooled;
- McNemar's test over paired episodes: Connor's (1987, Biometrics 43:207) size from the
  two discordance rates;
- Wilcoxon's signed-rank test over paired episodes (route completion): Noether's (1987,
  JASA 82:645) size from the chance that two episodes' differences sum above zero;
- the Cochran-Armitage trend test: Nam's (1987, Biometrics 43:701) size per group, without
  the continuity correction.
"""

from __future__ import annotations

import math
import statistics

POWER = 0.8
MOST = 100  # seeds per row beyond which the figure is given as "more than"
MOST_TRIALS = 100 * MOST  # episodes or lights per row, the same for the counted tests


def _z(alpha: float, power: float) -> tuple[float, float]:
    from scipy import stats

    return stats.norm.ppf(1 - alpha / 2), stats.norm.ppf(power)


def _within(n: float, most: int) -> int | None:
    n = math.ceil(n - 1e-9)
    return n if n <= most else None


def seeds_for_power(a: list[float], b: list[float], alpha: float, power: float = POWER,
                    most: int = MOST) -> int | None:
    """Seeds per row for a two-sided Welch test of ``a`` against ``b`` (each at least two
    runs) to reach ``power``; None when the means are equal or it takes more than ``most``."""
    from scipy import stats

    diff = abs(statistics.fmean(a) - statistics.fmean(b))
    va, vb = statistics.variance(a), statistics.variance(b)
    if diff == 0:
        return None
    if va + vb == 0:
        return 2
    for n in range(2, most + 1):
        df = (n - 1) * (va + vb) ** 2 / (va ** 2 + vb ** 2)
        shift = diff / math.sqrt((va + vb) / n)
        crit = stats.t.ppf(1 - alpha / 2, df)
        if stats.nct.sf(crit, df, shift) + stats.nct.cdf(-crit, df, shift) >= power:
            return n
    return None


def trials_for_power(p_a: float, p_b: float, alpha: float, power: float = POWER,
                     most: int = MOST_TRIALS) -> int | None:
    """Trials per row (episodes, or lights passed) for a two-sided test of two proportions
    ``p_a`` and ``p_b`` in [0, 1] to reach ``power``; None when they are equal or it takes
    more than ``most``."""
    diff = abs(p_a - p_b)
    if diff == 0:
        return None
    z_a, z_b = _z(alpha, power)
    mean = (p_a + p_b) / 2
    n = (z_a * math.sqrt(2 * mean * (1 - mean)) + z_b * math.sqrt(p_a * (1 - p_a) + p_b * (1 - p_b))) ** 2 / diff ** 2
    return _within(n / 4 * (1 + math.sqrt(1 + 4 / (n * diff))) ** 2, most)


def pairs_for_power(p10: float, p01: float, alpha: float, power: float = POWER,
                    most: int = MOST_TRIALS) -> int | None:
    """Pairs (episodes both rows drive) for a two-sided McNemar test to reach ``power``,
    ``p10`` and ``p01`` the chances that only the first or only the second row succeeds;
    None when they are equal or it takes more than ``most``."""
    diff, discordant = abs(p10 - p01), p10 + p01
    if diff == 0:
        return None
    z_a, z_b = _z(alpha, power)
    return _within((z_a * math.sqrt(discordant) + z_b * math.sqrt(discordant - diff ** 2)) ** 2 / diff ** 2, most)


def signed_rank_pairs_for_power(d: list[float], alpha: float, power: float = POWER,
                                most: int = MOST_TRIALS) -> int | None:
    """Pairs for a two-sided Wilcoxon signed-rank test to reach ``power``, taking the
    observed differences ``d`` as their distribution (p', the chance that two differences
    sum above zero, from every two of them, a tie half); None when p' is 1/2 or it takes
    more than ``most``."""
    pairs = [(x, y) for i, x in enumerate(d) for y in d[i + 1:]]
    if not pairs:
        return None
    above = sum(1.0 if x + y > 0 else 0.5 if x + y == 0 else 0.0 for x, y in pairs) / len(pairs)
    if above == 0.5:
        return None
    z_a, z_b = _z(alpha, power)
    return _within((z_a + z_b) ** 2 / (3 * (above - 0.5) ** 2), most)


def trend_trials_for_power(rates: list[float], scores: list[float], alpha: float, power: float = POWER,
                           most: int = MOST_TRIALS) -> int | None:
    """Trials per group for a two-sided Cochran-Armitage test over groups with these event
    ``rates`` at ``scores`` to reach ``power``; None without a trend or beyond ``most``."""
    mean_x, mean_p = statistics.fmean(scores), statistics.fmean(rates)
    slope = sum((x - mean_x) * p for x, p in zip(scores, rates))
    if slope == 0:
        return None
    spread = sum((x - mean_x) ** 2 for x in scores)
    z_a, z_b = _z(alpha, power)
    n = (z_a * math.sqrt(mean_p * (1 - mean_p) * spread)
         + z_b * math.sqrt(sum((x - mean_x) ** 2 * p * (1 - p) for x, p in zip(scores, rates)))) ** 2 / slope ** 2
    return _within(n, most)


def needed(n: int | None, unit: str, most: int, same: bool) -> str:
    """A power figure as findings.md gives it: ``n`` runs per row, or why there is none."""
    if n is not None:
        return f"{n} {unit}"
    return "no difference" if same else f"> {most} {unit}"
