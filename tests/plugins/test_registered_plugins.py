"""Registry-driven: every registered sensor, town and agent, exercised by being registered.

Nothing here names a plugin; a new sensor, town or agent is tested by installing it.
"""

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from arl.config import ConfigError, build_plugin, conf_dir
from arl.registry import registry
from arl.sim.scene import WEATHERS

SENSORS, TOWNS, AGENTS = (registry(g).names() for g in ("sensors", "towns", "agents"))


@pytest.fixture(scope="module")
def world():
    from arl.sim.world import World

    w = World("town01", "regular")
    w.reset(0)
    for _ in range(40):
        w.step(w.expert_action())
    return w


@pytest.mark.parametrize("name", SENSORS)
def test_sensor_renders_a_town_frame(name, world):
    sensor = registry("sensors").get(name)()
    sensor.setup(world.static)
    frames = [sensor.render(world.frame_state(), w) for w in WEATHERS[:2]]
    for img in frames:
        assert img.dtype == np.uint8 and img.shape == tuple(sensor.shape) and img.std() > 5  # not blank
    assert np.array_equal(sensor.render(world.frame_state(), WEATHERS[0]), frames[0])


@pytest.mark.parametrize("name", TOWNS)
def test_town_is_driven_by_the_expert(name):
    from arl.sim.world import World

    for traffic in ("empty", "regular"):
        w = World(name, traffic)
        labels = w.reset(1)
        for _ in range(200):
            labels = w.step(w.expert_action())
            assert not labels["collision"]
        assert labels["route_progress"] > 0 and w.static.ground.ndim == 2 and len(w.static.light_poles) > 0


@pytest.fixture(scope="module")
def bc_run(tmp_path_factory):
    """A behaviour-cloning run folder as arl-train writes it (for agents that drive a model)."""
    from model_helpers import config_of

    run = tmp_path_factory.mktemp("bc_run")
    cfg = {"encoder": config_of("encoder", "tiny"), "objective": config_of("objective", "bc")}
    objective = build_plugin("objectives", cfg["objective"], build_plugin("encoders", cfg["encoder"]))
    (run / "checkpoints").mkdir()
    torch.save({"state_dict": objective.state_dict(), "arl_config": cfg}, run / "checkpoints" / "last.ckpt")
    return run


def _agent(name, model_ckpt=None):
    """The agent from its config file, resolved as arl-drive would with ground truth."""
    root = OmegaConf.create({"affordances": "ground_truth", "model_ckpt": model_ckpt,
                             "agent": OmegaConf.load(f"{conf_dir()}/agent/{name}.yaml")})
    return build_plugin("agents", OmegaConf.to_container(root, resolve=True)["agent"])


@pytest.mark.parametrize("name", AGENTS)
def test_agent_drives_a_few_frames(name, bc_run):
    from arl.sim.envs import TownEnv

    try:
        agent = _agent(name)
    except ConfigError as exc:  # an agent that drives a model: given a trained run
        assert "model_ckpt" in str(exc)
        agent = _agent(name, str(bc_run))
    env = TownEnv("town01", "regular", sensors=list(agent.sensors))
    obs, info = env.reset(seed=0)
    agent.reset()
    for _ in range(20):
        action = np.asarray(agent.act(obs, info), np.float32)
        assert action.shape == (3,) and -1 <= action[0] <= 1 and 0 <= action[1] <= 1 and 0 <= action[2] <= 1
        obs, _, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated)


@pytest.mark.parametrize("name", AGENTS)
def test_agent_leaves_the_process_thread_count(name, bc_run):
    """Torch's thread count is the process's: an agent built and driving in it keeps it."""
    from arl.sim.envs import TownEnv

    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        try:
            agent = _agent(name)
        except ConfigError:
            agent = _agent(name, str(bc_run))
        assert torch.get_num_threads() == 2
        env = TownEnv("town01", "empty", sensors=list(agent.sensors))
        obs, info = env.reset(seed=0)
        agent.reset()
        agent.act(obs, info)
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)
