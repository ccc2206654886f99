"""Shared fixtures: small synthetic datasets in the contract's format."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from arl.data.synthetic import make_dataset

os.environ.setdefault("WANDB_MODE", "offline")
os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")


@pytest.fixture(scope="session")
def frames_data(tmp_path_factory) -> Path:
    """4 episodes x 40 frames, one episode per shard, central camera only."""
    out = tmp_path_factory.mktemp("frames")
    make_dataset(out, episodes=4, frames_per_episode=40, episodes_per_shard=1)
    return out


@pytest.fixture(scope="session")
def three_camera_data(tmp_path_factory) -> Path:
    """3 episodes x 30 frames in 2 shards (two episodes share one), three cameras."""
    out = tmp_path_factory.mktemp("three_cams")
    make_dataset(out, episodes=3, frames_per_episode=30, episodes_per_shard=2,
                 cameras=("central", "left", "right"))
    return out
