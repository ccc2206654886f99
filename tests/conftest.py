"""Shared fixtures: small synthetic datasets in the contract's format."""

from __future__ import annotations

import os
import subprocess
import sys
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


def run_cli(*args: str, cwd: Path | None = None, env: dict | None = None, check: bool = True):
    """Run a console script as a user would, in a fresh process."""
    full_env = {**os.environ, **(env or {})}
    proc = subprocess.run(list(args), cwd=cwd, env=full_env, capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}")
    return proc


def python_cli(module: str, *args: str, **kw):
    return run_cli(sys.executable, "-m", module, *args, **kw)
