"""Exact resumption (issue #38 item 4): a run cut and resumed from last.ckpt ends with
the encoder of the uninterrupted run, to the bit. BC's heads drop out, so the training
step's random state has to resume too, not only the stream's position in its epoch."""

from pathlib import Path

import pytest
import torch

from arl.train.run import run

from arl.testing.compose import stage_config

QUIET = ["debug=default", "callbacks.progress.refresh_rate=0"]
# frames_data in batches of 8: an epoch is 20 batches from one slot, 10 from each of two
STEPS = 26


def encoder_after(run_dir: Path, data: Path, steps: int, workers: int) -> dict[str, torch.Tensor]:
    run(stage_config("train", run_dir, f"data.train={data}", *QUIET, f"trainer.max_steps={steps}",
                     f"data.num_workers={workers}"), run_dir)
    return torch.load(run_dir / "encoder.pt", weights_only=True)


@pytest.fixture(scope="module")
def uninterrupted(frames_data, tmp_path_factory):
    """The encoder of the whole run, by loader workers."""
    runs = {}

    def of(workers: int) -> dict[str, torch.Tensor]:
        if workers not in runs:
            runs[workers] = encoder_after(tmp_path_factory.mktemp("whole") / "run", frames_data, STEPS, workers)
        return runs[workers]

    return of


@pytest.mark.parametrize("workers, cut", [(0, 13), (1, 13), (0, 20), (2, 13)])
def test_a_cut_and_resumed_run_ends_with_the_uninterrupted_runs_encoder(frames_data, tmp_path, uninterrupted,
                                                                         workers, cut):
    """Cut mid-epoch (13; with two workers, the second's turn), or where an epoch ends (20)."""
    run_dir = tmp_path / "run"
    encoder_after(run_dir, frames_data, cut, workers)
    resumed = encoder_after(run_dir, frames_data, STEPS, workers)
    whole = uninterrupted(workers)
    assert resumed.keys() == whole.keys()
    assert [k for k in whole if not torch.equal(resumed[k], whole[k])] == []
