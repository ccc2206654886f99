"""Both objectives built from their shipped configs through arl's registry, on real batches."""

from importlib.resources import files

import pytest
import torch
from omegaconf import OmegaConf

from arl.config import ConfigError, build_plugin, conf_dir
from arl.data.datamodule import ShardDataModule
from arl.data.format import DatasetError
from arl_peers.pseudo_labels import InverseLabeller

# training_step logs through self.log; outside a Trainer Lightning warns and drops it
pytestmark = pytest.mark.filterwarnings("ignore:You are trying to `self.log\\(\\)`")


def objective_config(name, **overrides):
    cfg = OmegaConf.to_container(OmegaConf.load(files("arl_peers.conf") / "objective" / f"{name}.yaml"))
    return {**cfg, **overrides}


def tiny():
    return build_plugin("encoders", {"name": "tiny"})


def batch_of(data, pairs, offset=5):
    dm = ShardDataModule(str(data), batch_size=8, pairs=pairs, offset=offset, shuffle_buffer=1)
    dm.setup()
    return next(iter(dm.train_dataloader()))


@pytest.fixture(scope="module")
def inverse_run(tmp_path_factory):
    """A run folder as arl-train objective=inverse writes it (untrained weights)."""
    run = tmp_path_factory.mktemp("inverse_run")
    cfg = {"encoder": {"name": "tiny", "width": 8}, "data": {"offset": 5},
           "objective": OmegaConf.to_container(OmegaConf.load(f"{conf_dir()}/objective/inverse.yaml"))}
    objective = build_plugin("objectives", cfg["objective"], build_plugin("encoders", cfg["encoder"]))
    (run / "checkpoints").mkdir()
    torch.save({"state_dict": objective.state_dict(), "arl_config": cfg}, run / "checkpoints" / "last.ckpt")
    return run


@pytest.mark.parametrize("name,pairs", [("aco", False), ("ego_motion", True)])
def test_a_step_moves_the_encoder(name, pairs, pose_data):
    objective = build_plugin("objectives", objective_config(name), tiny())
    assert objective.needs_pairs is pairs
    loss = objective.training_step(batch_of(pose_data, pairs), 0)
    assert loss.ndim == 0 and torch.isfinite(loss)
    loss.backward()
    trunk = [p.grad for n, p in objective.encoder.named_parameters() if n.startswith("stages.")]
    assert all(g is not None and g.abs().sum() > 0 for g in trunk)


def test_pseudo_labels_are_the_inverse_models_steer(inverse_run, pose_data):
    aco = build_plugin("objectives", objective_config("aco", actions="inverse_model", inverse_run=str(inverse_run)),
                       tiny())
    assert aco.needs_pairs
    aco.train()
    assert not aco.labeller.training and not any(p.requires_grad for p in aco.labeller.parameters())
    batch = batch_of(pose_data, pairs=True)
    reference = InverseLabeller.from_run(inverse_run)
    with torch.no_grad():
        z_t = reference.encoder(batch["t"]["image"], batch["t"]["speed"], batch["t"]["command"])
        z_tk = reference.encoder(batch["tk"]["image"], batch["tk"]["speed"], batch["tk"]["command"])
        expected = reference.inverse_head(torch.cat([z_t, z_tk], 1))[:, 0].clamp(-1, 1)
    assert torch.allclose(aco.steer_of(batch), expected)
    assert not torch.allclose(expected, batch["t"]["action"][:, 0])
    stats = [b.clone() for b in aco.labeller.buffers()]
    aco.training_step(batch, 0).backward()
    assert all(torch.equal(a, b) for a, b in zip(stats, aco.labeller.buffers()))  # batch norm frozen


def test_pseudo_labels_need_the_inverse_runs_offset(inverse_run, pose_data):
    aco = build_plugin("objectives", objective_config("aco", actions="inverse_model", inverse_run=str(inverse_run)),
                       tiny())
    with pytest.raises(ConfigError, match=r"\(t, t\+5\) pairs, these are \(t, t\+3\); set data.offset=5"):
        aco.training_step(batch_of(pose_data, pairs=True, offset=3), 0)


@pytest.mark.parametrize("overrides,needle", [
    ({"actions": "youtube"}, "objective.actions: 'youtube' is not one of expert, inverse_model"),
    ({"actions": "inverse_model"}, "objective.inverse_run: not set"),
    ({"inverse_run": "/somewhere"}, "objective.inverse_run=/somewhere: only read with objective.actions=inverse_model"),
    ({"actions": "inverse_model", "inverse_run": "/nowhere"},
     "objective.inverse_run=/nowhere: no checkpoints/last.ckpt"),
    ({"augment": {"hue2": 0.1}}, "objective.augment.hue2: unknown key"),
    ({"augment": {"hue": 0.9}}, "objective.augment.hue: 0.9 is not in"),
    ({"temperature": 0}, "objective.temperature: must be > 0"),
])
def test_aco_config_errors_name_the_key(overrides, needle):
    with pytest.raises(ConfigError) as info:
        build_plugin("objectives", objective_config("aco", **overrides), tiny())
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_a_run_without_an_inverse_model_is_refused(tmp_path):
    cfg = {"encoder": {"name": "tiny"}, "data": {"offset": 5},
           "objective": OmegaConf.to_container(OmegaConf.load(f"{conf_dir()}/objective/bc.yaml"))}
    objective = build_plugin("objectives", cfg["objective"], tiny())
    (tmp_path / "checkpoints").mkdir()
    torch.save({"state_dict": objective.state_dict(), "arl_config": cfg}, tmp_path / "checkpoints" / "last.ckpt")
    with pytest.raises(ConfigError, match="its objective 'bc' has no inverse model"):
        build_plugin("objectives", objective_config("aco", actions="inverse_model", inverse_run=str(tmp_path)), tiny())


def test_ego_motion_without_poses_stops_with_the_key(no_pose_data):
    objective = build_plugin("objectives", objective_config("ego_motion"), tiny())
    with pytest.raises(DatasetError, match=r"'labels.pose'.*collect the data again with arl >= format version 2"):
        objective.training_step(batch_of(no_pose_data, pairs=True), 0)
