"""An error during arl-train ends the process with its one line and exit status 2 within
seconds, whatever the loader workers (issue #39, item 3: with workers it printed the line
and never exited, multiprocessing waiting at exit on workers that outlived its SIGTERM)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from arl.data.synthetic import make_dataset

from shard_helpers import with_meta

pytestmark = pytest.mark.cli  # every test here runs arl-train in a fresh process

KEY = "e000001_f000003"
#: far more than a run of these sizes takes (about 15 s on 2 busy cores), far less than forever
BOUND_S = 120


@pytest.fixture(scope="module")
def steer_7(tmp_path_factory) -> Path:
    """A dataset one of whose samples has action.steer = 7."""
    clean = tmp_path_factory.mktemp("clean")
    make_dataset(clean, episodes=2, frames_per_episode=10, episodes_per_shard=2)

    def steer(meta):
        meta["action"]["steer"] = 7
        return json.dumps(meta)

    return with_meta(clean, tmp_path_factory.mktemp("steer_7") / "data", "shard-000000.tar", KEY, steer)[0]


def train(data: Path, out: Path, *overrides: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")])}
    try:
        return subprocess.run(["arl-train", f"data.train={data}", f"out_dir={out}", "encoder=tiny",
                               "trainer.max_epochs=1", "data.batch_size=2", "data.shuffle_buffer=4",
                               "callbacks.progress.refresh_rate=0", *overrides],
                              env=env, capture_output=True, text=True, timeout=BOUND_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"arl-train {' '.join(overrides)} did not exit within {BOUND_S} s")


@pytest.mark.parametrize("workers", [0, 1, 2])
def test_a_bad_sample_in_a_worker_exits(steer_7, tmp_path, workers):
    proc = train(steer_7, tmp_path / "run", f"data.num_workers={workers}", "trainer.max_steps=-1")
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines()[-1] == (
        f"error: {steer_7 / 'shard-000000.tar'}: sample '{KEY}': action.steer = 7 is outside [-1, 1]")


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_a_full_disk_at_checkpoint_time_exits(frames_data, tmp_path):
    run_dir = tmp_path / "run"
    last = run_dir / "checkpoints" / "last.ckpt"
    proc = train(frames_data, run_dir, "data.num_workers=1", "trainer.max_steps=3",
                 "callbacks.checkpoint.every_n_train_steps=2", "+callbacks.full._target_=disk_full_callback.DiskFull")
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines()[-1] == (
        f"error: {last}: cannot write checkpoint (No space left on device); any earlier checkpoint there is "
        f"intact: once the folder takes it, the same command resumes")
    assert list(last.parent.iterdir()) == []  # neither a checkpoint nor its temporary
    assert not (run_dir / "encoder.pt").exists()
