"""A fine-tuning cut and resumed from last.ckpt ends with the uninterrupted run's model, to
the bit: the stream's place in its epoch, the global RNGs (the heads' dropout) and the
jitter's and speed dropout's own generator all resume."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from arl.config import ConfigError
from arl.probe.run import run
from arl.testing.compose import stage_config

from test_probe import _encoder_run

STEPS = 7
OPTIONS = ["mode=finetune", "batch_size=16", "augment.name=photometric", "augment.gamma=0.5", "speed_dropout=0.3",
           "progress=false"]


def model_after(run_dir: Path, ckpt: Path, data: Path, steps: int, *extra: str) -> dict[str, torch.Tensor]:
    run(stage_config("probe", run_dir, f"encoder_ckpt={ckpt}", f"data.train={data}", f"data.test={data}",
                     f"steps={steps}", *OPTIONS, *extra), run_dir)
    return torch.load(run_dir / "affordance_model.pt", weights_only=True)


@pytest.mark.parametrize("workers, cut", [(0, 3), (1, 3), (0, 5)])
def test_a_cut_and_resumed_fine_tuning_ends_with_the_uninterrupted_model(frames_data, tmp_path, workers, cut,
                                                                         caplog):
    """frames_data in batches of 16: an epoch is 10 batches; cut at 3 and 5, in its first half."""
    ckpt = _encoder_run(tmp_path, "none", frames_data)
    whole = model_after(tmp_path / "whole", ckpt, frames_data, STEPS, f"data.num_workers={workers}")
    model_after(tmp_path / "cut", ckpt, frames_data, cut, f"data.num_workers={workers}")
    caplog.clear()
    with caplog.at_level("INFO", logger="arl.probe"):
        resumed = model_after(tmp_path / "cut", ckpt, frames_data, STEPS, f"data.num_workers={workers}")
    assert f"resuming from {tmp_path / 'cut' / 'checkpoints' / 'last.ckpt'}" in caplog.text
    flat = lambda m: {k: v for k, v in m.items() if isinstance(v, torch.Tensor)}  # noqa: E731
    assert flat(resumed).keys() == flat(whole).keys()
    assert [k for k, v in flat(whole).items() if not torch.equal(flat(resumed)[k], v)] == []


def test_resume_never_refuses_a_folder_with_a_checkpoint_and_keeps_it(frames_data, tmp_path):
    ckpt = _encoder_run(tmp_path, "none", frames_data)
    out = tmp_path / "ft"
    model_after(out, ckpt, frames_data, 2, "data.num_workers=0")
    before = (out / "config.yaml").read_bytes()
    with pytest.raises(ConfigError, match=r"last.ckpt: the run folder already holds a run; use another out_dir or "
                                          r"resume=auto"):
        model_after(out, ckpt, frames_data, 4, "data.num_workers=0", "resume=never")
    assert (out / "config.yaml").read_bytes() == before
