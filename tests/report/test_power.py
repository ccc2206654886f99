"""The runs a comparison would need, against textbook sample sizes."""

import pytest

from arl.report import claims as C
from arl.report.power import (pairs_for_power, seeds_for_power, signed_rank_pairs_for_power, trend_trials_for_power,
                              trials_for_power)


def sample(mean: float, sd: float) -> list[float]:
    """Three values with exactly this mean and sample standard deviation."""
    return [mean - sd, mean, mean + sd]


@pytest.mark.parametrize("effect, n", [(1.0, 17), (0.5, 64), (2.0, 6)])
def test_seeds_match_the_t_test_sample_sizes(effect, n):
    """Equal spreads: Welch is Student's test, whose n per group for 80 % power at
    alpha 0.05 two-sided is 17 for Cohen's d = 1, 64 for 0.5 and 6 for 2 (G*Power)."""
    assert seeds_for_power(sample(effect, 1.0), sample(0.0, 1.0), 0.05) == n


def test_seeds_edge_cases():
    assert seeds_for_power(sample(3.0, 1.0), sample(3.0, 2.0), 0.05) is None   # no difference
    assert seeds_for_power([1.0, 1.0], [2.0, 2.0], 0.05) == 2                # no spread at all
    assert seeds_for_power(sample(0.1, 1.0), sample(0.0, 1.0), 0.05, most=20) is None  # beyond most


def test_trials_match_fleiss():
    """0.6 against 0.4, alpha 0.05 two-sided, 80 % power: 97 per group without the
    continuity correction, 107 with it (Fleiss, Statistical Methods for Rates and Proportions)."""
    assert trials_for_power(0.6, 0.4, 0.05) == 107
    assert trials_for_power(0.4, 0.6, 0.05) == 107
    assert trials_for_power(0.3, 0.3, 0.05) is None
    assert trials_for_power(0.51, 0.5, 0.05, most=1000) is None


def test_pairs_match_connors_formula():
    """Connor (1987): n = (z_a sqrt(psi) + z_b sqrt(psi - delta^2))^2 / delta^2 pairs, psi
    the discordant share and delta their difference. By hand for 0.2 and 0.1 at alpha
    0.05 and 80 % power: (1.95996 x 0.54772 + 0.84162 x 0.53852)^2 / 0.01 = 233.1 -> 234."""
    assert pairs_for_power(0.2, 0.1, 0.05) == pairs_for_power(0.1, 0.2, 0.05) == 234
    assert pairs_for_power(0.1, 0.1, 0.05) is None
    assert pairs_for_power(0.011, 0.01, 0.05) is None  # beyond most


def test_signed_rank_pairs_match_noethers_formula():
    """Noether (1987): n = (z_a + z_b)^2 / (3 (p' - 1/2)^2). Differences 1, 1, 1, -1: of the
    six pairs three sum above zero and three to zero, p' = 0.75, n = 7.849 / 0.1875 -> 42."""
    assert signed_rank_pairs_for_power([1.0, 1.0, 1.0, -1.0], 0.05) == 42
    assert signed_rank_pairs_for_power([1.0, -1.0], 0.05) is None  # p' = 1/2


def test_trend_trials_with_two_groups_are_the_uncorrected_two_proportion_size():
    """Nam's (1987) size for the Cochran-Armitage test over two groups is the two-proportion
    size without continuity correction: 97 per group for 0.6 against 0.4 (Fleiss)."""
    assert trend_trials_for_power([0.4, 0.6], [0, 1], 0.05) == trend_trials_for_power([0.6, 0.4], [0, 1], 0.05) == 97
    assert trend_trials_for_power([0.3, 0.3, 0.3], [0, 1, 2], 0.05) is None


def test_the_findings_column_is_for_comparisons_that_came_out_neither():
    a, b = sample(75, 3), sample(68, 4)  # near Table 2's inverse red light
    rows = {"inverse": [{"red_light": {"f1": v / 100}} for v in a],
            "inverse random": [{"red_light": {"f1": v / 100}} for v in b]}
    probe = C.probe_comparison(rows, "red_light.f1", "inverse", "inverse random")
    assert probe.entry == (pytest.approx(0.0774, abs=1e-4), "for")
    assert probe.line("neither", 0.0774).endswith("| neither | 6 seeds |") and seeds_for_power(a, b, C.ALPHA) == 6
    assert probe.line("for", 0.01).endswith("| for | – |")  # already told apart
    one_seed = C.probe_comparison({"a": rows["inverse"][:1], "b": rows["inverse random"]}, "red_light.f1", "a", "b")
    assert one_seed.state == "missing" and one_seed.line("missing", None).endswith("| missing | – |")
