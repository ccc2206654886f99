"""The objectives through arl-train, as users run them, with no change to arl."""

import math

import pytest
import torch
import yaml

from arl.config import build_plugin

from peers_cli import logged, run, train


def _trained(out, steps):
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["global_step"] == steps
    spec = yaml.safe_load((out / "encoder.yaml").read_text())
    build_plugin("encoders", spec).load_state_dict(torch.load(out / "encoder.pt", weights_only=True))
    return ckpt


def test_aco_trains_with_expert_steer(pose_data, tmp_path):
    out = tmp_path / "aco"
    train(out, pose_data, "objective=aco", "trainer.max_steps=3", "objective.steer_threshold=0.05")
    ckpt = _trained(out, 3)
    assert ckpt["arl_config"]["objective"]["steer_threshold"] == 0.05
    assert ckpt["arl_config"]["objective"]["augment"]["hue"] == 0.1
    assert not any(k.startswith("labeller.") for k in ckpt["state_dict"])
    for key in ("train/loss", "train/instance", "train/action", "train/action_positives"):
        values = logged(out, key)
        assert len(values) == 3 and all(math.isfinite(v) for v in values)
    assert all(1 <= v <= 8 for v in logged(out, "train/action_positives"))


def test_ego_motion_trains_on_poses(pose_data, tmp_path):
    out = tmp_path / "ego"
    train(out, pose_data, "objective=ego_motion", "trainer.max_steps=3", "data.offset=4")
    _trained(out, 3)
    assert len(logged(out, "train/yaw_l1")) == 3 and len(logged(out, "train/translation_l1")) == 3


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_ego_motion_on_format_1_data_ends_in_one_line(no_pose_data, tmp_path):
    proc = train(tmp_path / "ego", no_pose_data, "objective=ego_motion", "trainer.max_steps=2", check=False)
    assert proc.returncode == 2
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("error: ") and "'labels.pose'" in last and "arl >= format version 2" in last
    assert not (tmp_path / "ego" / "encoder.pt").exists()


@pytest.mark.slow
def test_aco_pseudo_labels_from_an_inverse_run_on_a_labelled_share(pose_data, tmp_path):
    """ACO's recipe: an inverse model on a labelled share labels the steer of all the data."""
    share = tmp_path / "labelled"
    run("arl", "data", "subset", str(pose_data), "--fraction", "0.5", "--out", str(share), "--window", "10")
    inverse = tmp_path / "inverse"
    train(inverse, share, "objective=inverse", "trainer.max_steps=2")
    out = tmp_path / "aco"
    train(out, pose_data, "objective=aco", "objective.actions=inverse_model",
          f"objective.inverse_run={inverse}", "trainer.max_steps=2")
    state = _trained(out, 2)["state_dict"]
    inverse_state = torch.load(inverse / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
    for key in ("encoder.stages.0.0.weight", "inverse_head.0.weight", "encoder.stages.0.1.running_mean"):
        assert torch.equal(state[f"labeller.{key}"], inverse_state[key])  # labelled by that run, untouched
