"""The car's motion from two poses, in the car's frame at t; the missing-pose error."""

import math

import pytest
import torch

from arl.data.datamodule import ShardDataModule
from arl.data.format import DatasetError
from arl_peers.motion import motion_targets, relative_motion


@pytest.mark.parametrize("pose_t,pose_tk,expected", [
    ((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), (2.0, 0.0, 0.0)),                       # east, straight on
    ((0.0, 0.0, math.pi / 2), (0.0, 2.0, math.pi / 2), (2.0, 0.0, 0.0)),       # north, straight on
    ((1.0, 1.0, 0.0), (1.0, 2.0, math.pi / 4), (0.0, 1.0, math.pi / 4)),       # 1 m to the left, turning left
    ((0.0, 0.0, math.pi / 2), (1.0, 1.0, 0.0), (1.0, -1.0, -math.pi / 2)),     # ahead and right, turning right
    ((0.0, 0.0, 3.1), (0.0, 0.0, -3.1), (0.0, 0.0, 2 * math.pi - 6.2)),        # yaw wraps across pi
])
def test_relative_motion_by_hand(pose_t, pose_tk, expected):
    out = relative_motion(torch.tensor([pose_t], dtype=torch.float64), torch.tensor([pose_tk], dtype=torch.float64))
    assert torch.allclose(out[0], torch.tensor(expected, dtype=torch.float64), atol=1e-9)


def _pairs(data, offset=5):
    dm = ShardDataModule(str(data), batch_size=8, pairs=True, offset=offset, shuffle_buffer=1)
    dm.setup()
    return next(iter(dm.train_dataloader()))


def test_targets_of_a_pair_batch_follow_the_poses(pose_data):
    batch = _pairs(pose_data)
    target = motion_targets(batch)
    assert target.shape == (8, 3) and target.dtype == torch.float32
    for i in range(8):
        p, q = batch["t"]["meta"][i]["labels"]["pose"], batch["tk"]["meta"][i]["labels"]["pose"]
        c, s = math.cos(p["yaw"]), math.sin(p["yaw"])
        dx, dy = q["x"] - p["x"], q["y"] - p["y"]
        assert math.isclose(float(target[i, 0]), c * dx + s * dy, abs_tol=1e-5)
        assert math.isclose(float(target[i, 1]), -s * dx + c * dy, abs_tol=1e-5)
        assert math.isclose(float(target[i, 2]), q["yaw"] - p["yaw"], abs_tol=1e-5)
    assert (target[:, 0] >= 0).all()  # the synthetic car never reverses


def test_missing_pose_is_named_with_its_sample(no_pose_data):
    batch = _pairs(no_pose_data)
    with pytest.raises(DatasetError) as info:
        motion_targets(batch)
    message = str(info.value)
    assert "\n" not in message and "'labels.pose'" in message and "format version 2" in message
    assert batch["t"]["key"][0] in message and batch["t"]["url"][0] in message
