"""The runs a comparison would need, against textbook sample sizes."""

import pytest

from arl.report import findings as F
from arl.report.power import seeds_for_power, trials_for_power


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


def test_the_findings_column_is_for_comparisons_that_came_out_neither():
    a, b = sample(75, 3), sample(68, 4)  # Table 2's inverse red light, p = 0.063
    probe = F.Comparison("red_light.f1", "inverse", "inverse random", a, b, False, F.welch_p(a, b), F.PROBE_TEST)
    assert probe.outcome == "neither"
    assert probe.runs_for_power == f"{seeds_for_power(a, b, F.ALPHA)} seeds" == "6 seeds"
    a = sample(70, 2)
    found = F.Comparison("vehicle_hazard.f1", "inverse", "none", a, sample(34, 1), False,
                         F.welch_p(a, sample(34, 1)), F.PROBE_TEST)
    assert found.outcome == "for" and found.runs_for_power == "–"  # already told apart
    drive = F.Comparison("success %", "bc", "bc end_to_end", [60.0], [40.0], False, 0.2, F.DRIVE_TEST,
                         ran=True, unit="episodes")
    assert drive.runs_for_power == "107 episodes"
    assert F.Comparison("success %", "a", "b", [], [40.0], False, None, F.DRIVE_TEST).runs_for_power == "–"
    one_seed = F.Comparison("red_light.f1", "a", "b", [70.0], sample(60, 3), False, None, F.PROBE_TEST)
    assert one_seed.runs_for_power == "–"
    assert "| 107 episodes |" in drive.line()

