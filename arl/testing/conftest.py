"""The data the kit tests on (its option and parametrisation: arl.testing.plugin).

Each fixture imports what it builds when first used: a kit run for one plugin group
loads only the stages its tests use."""

from __future__ import annotations

import os

import numpy as np
import pytest
import torch

os.environ.setdefault("WANDB_MODE", "offline")
os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")


@pytest.fixture(autouse=True)
def _seeded():
    """Each test draws its own tensors: the order the tests run in must not change them."""
    torch.manual_seed(0)
    np.random.seed(0)


@pytest.fixture(scope="session")
def selected(request) -> dict[str, list[str]]:
    from arl.testing.plugin import selection_of

    return selection_of(request.config)


@pytest.fixture(scope="session")
def frames_data(tmp_path_factory):
    """Synthetic frames in the dataset format (4 episodes x 40 frames, central camera,
    the world's labels ``pose``, distances and light state among them)."""
    from arl.data.synthetic import make_dataset

    out = tmp_path_factory.mktemp("kit_frames")
    make_dataset(out, episodes=4, frames_per_episode=40, episodes_per_shard=1)
    return out


def collectable_sensors(names) -> list[str]:
    from arl.sim.sensor import sensor_spec

    return [n for n in names if sensor_spec(n).collectable]


@pytest.fixture(scope="session")
def town_data(tmp_path_factory, selected):
    """A dataset folder collected by arl-collect in town01 (expert, 2 episodes of 16
    frames) with the central camera and every selected sensor it can store."""
    from arl.collect.run import run
    from arl.sim.sensor import CENTRAL
    from arl.testing.compose import stage_config

    out = tmp_path_factory.mktemp("kit_town_data")
    cameras = list(dict.fromkeys([CENTRAL, *collectable_sensors(selected["arl.sensors"])]))
    cfg = stage_config("collect", out, "town=town01", "traffic=regular", "episodes=2", "frames_per_episode=16",
                       "workers=1", "progress=false", "jaywalk_rate=0.2", f"cameras=[{','.join(cameras)}]")
    run(cfg, out)
    return out


@pytest.fixture(scope="session")
def world():
    """town01 in regular traffic, 40 expert frames in (for sensors to render)."""
    from arl.sim.world import World

    w = World("town01", "regular")
    w.reset(0)
    for _ in range(40):
        w.step(w.expert_action())
    return w


@pytest.fixture(scope="session")
def smallest_encoder() -> str:
    """The installed encoder with the fewest parameters: what objectives are trained with."""
    from arl.config import build_plugin
    from arl.registry import registry
    from arl.testing.compose import plugin_config

    sizes = {name: sum(p.numel() for p in build_plugin("encoders", plugin_config("encoder", name)).parameters())
             for name in registry("encoders").names()}
    return min(sizes, key=lambda n: (sizes[n], n))


@pytest.fixture(scope="session")
def bc_run(tmp_path_factory, smallest_encoder):
    """A behaviour-cloning run folder as arl-train writes it, for agents that drive a model."""
    from arl.config import build_plugin
    from arl.testing.compose import plugin_config

    run = tmp_path_factory.mktemp("kit_bc_run")
    cfg = {"encoder": plugin_config("encoder", smallest_encoder), "objective": plugin_config("objective", "bc")}
    objective = build_plugin("objectives", cfg["objective"], build_plugin("encoders", cfg["encoder"]))
    (run / "checkpoints").mkdir()
    torch.save({"state_dict": objective.state_dict(), "arl_config": cfg}, run / "checkpoints" / "last.ckpt")
    return run


@pytest.fixture(scope="session")
def probe_run(tmp_path_factory, smallest_encoder):
    """An arl-probe run folder (affordance model of every installed affordance, untrained
    linear heads), for agents that drive a probe run's predictions."""
    from arl.config import build_plugin
    from arl.probe.model import AffordanceModel, affordances_by_name
    from arl.registry import registry
    from arl.testing.compose import plugin_config

    run = tmp_path_factory.mktemp("kit_probe_run")
    spec = plugin_config("encoder", smallest_encoder)
    model = AffordanceModel(build_plugin("encoders", spec), spec,
                            affordances_by_name(registry("affordances").names()), "linear")
    model.save(run)
    return run
