"""arl bench drive: its records (the figures themselves are the benchmark's, not a test's)."""

from __future__ import annotations

import pytest

from arl.bench.drive import run


def test_drive_bench_gives_batched_model_and_standing_frames_per_s():
    batched, model, standing = run(encoders=("tiny",), frames=5, repeats=1, full=False, batch=2, routes=2,
                                   max_steps=5)
    assert batched["name"] == "drive_batched" and batched["batch"] == 2 and batched["same_episodes"]
    assert batched["frames"] == 10 and batched["speedup"] == batched["frames_per_s"] / \
        batched["one_at_a_time_frames_per_s"]
    assert batched["simulator_frames_per_s"] > 0
    assert model["name"] == "drive_model" and model["encoder"] == "tiny" and model["frames_per_s"] > 0
    assert standing["name"] == "drive_standing" and standing["encoder"] == "tiny"
    assert standing["speedup"] == standing["frames_per_s"] / standing["computed_frames_per_s"]


def test_against_a_ref_that_is_no_commit_is_one_line():
    from arl.config import ConfigError

    with pytest.raises(ConfigError, match=r"^--against no-such-ref: no git commit to check out in "):
        list(run(encoders=("tiny",), against="no-such-ref"))


@pytest.mark.slow
def test_against_times_this_code_and_the_ref_alternated():
    (row,) = run(encoders=("tiny",), frames=5, repeats=1, batch=2, routes=2, max_steps=5, against="HEAD")
    assert row["name"] == "drive_against" and row["ref"] == "HEAD" and row["batch"] == 2
    assert row["speedup"] == row["frames_per_s"] / row["ref_frames_per_s"]
    assert row["by_parts"] == pytest.approx(row["one_at_a_time_speedup"] * row["batching_speedup"])
    assert row["standing_speedup"] == row["standing_frames_per_s"] / row["ref_standing_frames_per_s"]
