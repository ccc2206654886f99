"""How many runs a comparison would need to tell its two rows apart.

A comparison that comes out *neither* may be a real difference hidden by too few runs or
no difference at all; the verdict cannot say which. Taking the observed means and spreads
as the truth, these give the smallest number of runs per row at which the comparison's own
test would reject with probability ``POWER`` at ``ALPHA``: what a "cannot tell" would cost
to answer. It is a planning figure, not evidence (the observed difference of 3 runs is
itself noisy, so the figure is rough, and small differences need many runs by it).

- Welch t-test over pre-training seeds: the exact power of the test for ``n`` seeds per
  row, from the noncentral t distribution with the Welch-Satterthwaite degrees of freedom.
- Fisher's exact test over episodes (or lights passed): the normal approximation for two
  proportions with Fleiss' continuity correction, which tracks the exact test closely.
"""

from __future__ import annotations

import math
import statistics

POWER = 0.8
MOST = 100  # seeds per row beyond which the figure is given as "more than"
MOST_TRIALS = 100 * MOST  # episodes or lights per row, the same for the counted tests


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
    from scipy import stats

    diff = abs(p_a - p_b)
    if diff == 0:
        return None
    z_a, z_b = stats.norm.ppf(1 - alpha / 2), stats.norm.ppf(power)
    mean = (p_a + p_b) / 2
    n = (z_a * math.sqrt(2 * mean * (1 - mean)) + z_b * math.sqrt(p_a * (1 - p_a) + p_b * (1 - p_b))) ** 2 / diff ** 2
    n = n / 4 * (1 + math.sqrt(1 + 4 / (n * diff))) ** 2
    n = math.ceil(n - 1e-9)
    return n if n <= most else None
