"""Driving fixtures: the tuned ground-truth agent's config and small envs."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from arl.config import conf_dir


@pytest.fixture(scope="session")
def gt_agent_cfg() -> dict:
    cfg = OmegaConf.load(f"{conf_dir()}/agent/affordances.yaml")
    cfg.affordances, cfg.model_ckpt = "ground_truth", None
    return OmegaConf.to_container(cfg, resolve=True)


@pytest.fixture(scope="session")
def empty_env():
    from arl.drive.episode import make_env

    return make_env("town01", "empty")
