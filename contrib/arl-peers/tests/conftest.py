"""Fixtures of arl-peers' tests: small synthetic datasets, with and without poses."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import torch

from peers_data import pose_dataset

os.environ.setdefault("WANDB_MODE", "offline")
os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")


@pytest.fixture(autouse=True)
def _seeded():
    """Each test draws its own tensors: the suite's order must not change them."""
    torch.manual_seed(0)


@pytest.fixture(scope="session")
def pose_data(tmp_path_factory) -> Path:
    """3 episodes x 30 frames, one per shard, with ``labels.pose``."""
    return pose_dataset(tmp_path_factory.mktemp("pose_data"))


@pytest.fixture(scope="session")
def no_pose_data(tmp_path_factory) -> Path:
    """The same frames without ``labels.pose`` (as data of another source may come)."""
    return pose_dataset(tmp_path_factory.mktemp("no_pose_data"), poses=False)
