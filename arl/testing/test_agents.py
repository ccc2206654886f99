"""Every selected agent, built from its own config as arl-drive builds it, drives a few
frames: with ``affordances=ground_truth`` and no model, or, when it refuses for want of
one (a ConfigError), with an arl-train bc run, then an arl-probe run."""

import numpy as np
import pytest
import torch

from arl.config import ConfigError, build_plugin
from arl.sim.envs import TownEnv
from arl.testing.compose import plugin_config


def _agent(name, runs):
    first = None
    for run in (None, *runs):
        try:
            return build_plugin("agents", plugin_config("agent", name, "affordances=ground_truth",
                                                         f"model_ckpt={'null' if run is None else run}"))
        except ConfigError as exc:  # an agent that drives a model: try the next kind of run
            assert "\n" not in str(exc), "a refusal is one line"
            first = first or exc
    raise first


@pytest.fixture(scope="module")
def runs(bc_run, probe_run):
    return bc_run, probe_run


def test_agent_drives_a_few_frames(agent_name, runs):
    agent = _agent(agent_name, runs)
    env = TownEnv("town01", "regular", sensors=list(agent.sensors))
    obs, info = env.reset(seed=0)
    agent.reset()
    for _ in range(20):
        action = np.asarray(agent.act(obs, info), np.float32)
        assert action.shape == (3,) and -1 <= action[0] <= 1 and 0 <= action[1] <= 1 and 0 <= action[2] <= 1
        obs, _, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated)


def test_agent_leaves_the_process_thread_count(agent_name, runs):
    """Torch's thread count is the process's: an agent built and driving in it keeps it."""
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        agent = _agent(agent_name, runs)
        assert torch.get_num_threads() == 2
        env = TownEnv("town01", "empty", sensors=list(agent.sensors))
        obs, info = env.reset(seed=0)
        agent.reset()
        agent.act(obs, info)
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)
