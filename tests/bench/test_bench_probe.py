"""arl bench probe: the jitter row's record (the figures are the benchmark's, not a test's)."""

from __future__ import annotations

import arl.probe.hue
from arl.bench.probe import _jitter


def test_jitter_row_times_both_hue_paths_and_leaves_the_compiled_one_on():
    before = arl.probe.hue.numba_imports
    row = _jitter(1, batch=4)
    assert row["name"] == "probe_jitter" and row["batch"] == 4 and row["repeats"] == 1
    assert row["speedup"] == row["torchvision_ms"] / row["compiled_ms"] and row["step_ms"] > 0
    assert arl.probe.hue.numba_imports is before
