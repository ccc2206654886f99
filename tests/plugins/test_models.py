"""Registry-driven: every registered encoder and objective, trained for a few steps.

A new plugin is tested here by being registered; nothing in this file names one.
"""

import pytest
import torch

from arl.config import ConfigError, build_plugin
from arl.data.datamodule import ShardDataModule
from arl.registry import registry

from model_helpers import config_of, train_steps

ENCODERS = registry("encoders").names()
OBJECTIVES = registry("objectives").names()
BIG = {"resnet34"}  # ~3.5 images/s on 2 CPU cores: a-few-steps tests only


def make_encoder(name):
    return build_plugin("encoders", config_of("encoder", name))


@pytest.mark.parametrize("name", ENCODERS)
def test_encoder_interface(name):
    torch.manual_seed(0)
    enc = make_encoder(name).eval()
    img = torch.randint(0, 256, (2, 3, 88, 200), dtype=torch.uint8)
    z = enc(img, torch.tensor([0.0, 5.0]), torch.tensor([0, 3]))
    assert z.shape == (2, enc.out_dim) == (2, 512)
    maps = enc.feature_maps(img)
    assert len(maps) >= 2 and all(m.dim() == 4 and m.shape[0] == 2 for m in maps.values())
    assert enc.image_features(img).shape == (2, enc.image_dim)
    assert enc.stage_channels() == {k: m.shape[1] for k, m in maps.items()}
    # the measurements matter: same image, other speed or command, other z
    assert not torch.allclose(z[0], enc(img[:1], torch.tensor([5.0]), torch.tensor([0]))[0])
    assert not torch.allclose(enc(img[:1], torch.tensor([0.0]), torch.tensor([2]))[0], z[0])


@pytest.mark.parametrize("encoder", [pytest.param(e, marks=pytest.mark.slow) if e in BIG else e for e in ENCODERS])
@pytest.mark.parametrize("objective", OBJECTIVES)
def test_objective_trains_encoder(objective, encoder, frames_data, tmp_path, monkeypatch):
    torch.manual_seed(0)
    cfg = config_of("objective", objective)
    cls = registry("objectives").get(objective)
    enc = make_encoder(encoder)
    if objective == "imagenet":
        _standin_cache(tmp_path, monkeypatch)
        if not hasattr(enc, "load_imagenet"):
            with pytest.raises(ValueError, match="has no ImageNet weights"):
                build_plugin("objectives", cfg, enc)
            return
    obj = build_plugin("objectives", cfg, enc)
    if not cls.trains:
        assert len(list(obj.encoder.state_dict())) > 0
        return
    losses, changed = train_steps(obj, frames_data, steps=2 if encoder in BIG else 3,
                             batch_size=2 if encoder in BIG else 8)
    assert len(losses) >= 2
    trunk = [k for k in changed if not k.startswith(("speed_mlp", "command_mlp", "join"))]
    assert trunk, "the image trunk received no gradient"


def test_bc_lowers_its_loss(frames_data):
    torch.manual_seed(0)
    obj = build_plugin("objectives", {**config_of("objective", "bc"), "lr": 1e-3}, make_encoder("tiny"))
    losses, _ = train_steps(obj, frames_data, steps=20, batch_size=16)
    assert sum(losses[-5:]) / 5 < sum(losses[:5]) / 5


@pytest.mark.parametrize("stop", [True, False])
def test_forward_target_gradient_is_a_choice(frames_data, stop):
    torch.manual_seed(0)
    cfg = {**config_of("objective", "forward"), "forward_weight": 1.0, "stop_target_grad": stop}
    obj = build_plugin("objectives", cfg, make_encoder("tiny"))
    obj.log = lambda *a, **k: None
    dm = ShardDataModule(str(frames_data), batch_size=4, num_workers=0, pairs=True)
    dm.setup()
    batch = next(iter(dm.train_dataloader()))
    z = {"t": torch.randn(4, 512, requires_grad=True), "tk": torch.randn(4, 512, requires_grad=True)}
    obj.encode_view = lambda view: z["t"] if view is batch["t"] else z["tk"]
    obj.training_step(batch, 0).backward()
    assert z["t"].grad.abs().sum() > 0
    target_grad = 0.0 if z["tk"].grad is None else float(z["tk"].grad.abs().sum())
    assert (target_grad == 0.0) == stop


def test_unknown_objective_parameter_is_an_error():
    with pytest.raises(ConfigError,
                       match=r"objective.speed_wieght: not a parameter of objective 'bc'; parameters: .*speed_weight"):
        build_plugin("objectives", {"name": "bc", "speed_wieght": 0.1}, make_encoder("tiny"))


def test_unknown_encoder_lists_installed():
    from arl.registry import PluginError
    with pytest.raises(PluginError, match="unknown encoder 'resnet50'; installed: resnet34, tiny"):
        build_plugin("encoders", {"name": "resnet50"})


def test_stdim_stage_must_exist():
    with pytest.raises(ValueError, match="encoder has no stage 'layer9'; stages: layer1, layer2, layer3, layer4"):
        build_plugin("objectives", {"name": "stdim", "stage": "layer9"}, make_encoder("tiny"))


# ---- ImageNet weights: from torchvision's cache only

def _standin_cache(tmp_path, monkeypatch):
    from torchvision.models import ResNet34_Weights, resnet34
    monkeypatch.setenv("TORCH_HOME", str(tmp_path))
    ckpt = tmp_path / "hub" / "checkpoints"
    ckpt.mkdir(parents=True)
    torch.manual_seed(123)
    state = resnet34().state_dict()
    torch.save(state, ckpt / ResNet34_Weights.IMAGENET1K_V1.url.rsplit("/", 1)[1])
    return state


def test_imagenet_weights_load_from_cache(tmp_path, monkeypatch):
    state = _standin_cache(tmp_path, monkeypatch)
    obj = build_plugin("objectives", {"name": "imagenet"}, make_encoder("resnet34"))
    assert torch.equal(obj.encoder.trunk.conv1.weight, state["conv1.weight"])
    assert torch.equal(obj.encoder.trunk.layer4[2].bn2.running_var, state["layer4.2.bn2.running_var"])


def test_imagenet_weights_missing_say_where(tmp_path, monkeypatch):
    monkeypatch.setenv("TORCH_HOME", str(tmp_path))
    with pytest.raises(FileNotFoundError, match=rf"ImageNet weights not found at "
                                                rf"{tmp_path}/hub/checkpoints/resnet34-b627a593.pth: download https://"):
        build_plugin("encoders", {"name": "resnet34", "pretrained": True})


def test_imagenet_needs_an_encoder_with_imagenet_weights():
    with pytest.raises(ValueError, match="has no ImageNet weights; use encoder=resnet34"):
        build_plugin("objectives", {"name": "imagenet"}, make_encoder("tiny"))
