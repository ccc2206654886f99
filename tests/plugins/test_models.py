"""The built-in encoders and objectives beyond the plugin kit's tests (arl/testing runs
those on every registered one): losses fall, options do what they say, ImageNet weights
come from the local cache only, parameters are checked."""

import pytest
import torch

from arl.config import ConfigError, build_plugin
from arl.data.datamodule import ShardDataModule
from arl.testing.compose import plugin_config
from arl.testing.steps import train_steps


def make_encoder(name):
    return build_plugin("encoders", plugin_config("encoder", name))


def test_bc_lowers_its_loss(frames_data):
    torch.manual_seed(0)
    obj = build_plugin("objectives", {**plugin_config("objective", "bc"), "lr": 1e-3}, make_encoder("tiny"))
    losses, _ = train_steps(obj, frames_data, steps=20, batch_size=16)
    assert sum(losses[-5:]) / 5 < sum(losses[:5]) / 5


def test_logged_losses_are_the_means_over_each_logging_interval(frames_data, tmp_path, monkeypatch):
    """With log_every_n_steps=2, train/loss and train/<part> at a logged step are the means
    of the steps since the previous one; a run resumed mid-interval starts its mean afresh."""
    import csv

    from arl.objectives.module import Objective
    from arl.testing.compose import stage_config
    from arl.train.run import run

    seen, log_losses = {}, Objective.log_losses

    def spy(self, losses, batch_size):
        seen[self.global_step] = {k: float(v.detach()) for k, v in losses.items()}
        return log_losses(self, losses, batch_size)

    monkeypatch.setattr(Objective, "log_losses", spy)
    out = tmp_path / "run"
    for steps in (3, 6):  # the second resumes from last.ckpt at step 3, in the middle of an interval
        run(stage_config("train", out, f"data.train={frames_data}", "objective=bc", "debug=default",
                         "callbacks.progress.refresh_rate=0", f"trainer.max_steps={steps}",
                         "trainer.log_every_n_steps=2"), out)
    logged = {}
    for path in sorted((out / "logs").glob("version_*/metrics.csv")):
        logged |= {int(r["step"]): r for r in csv.DictReader(open(path)) if r.get("train/loss")}
    assert sorted(seen) == list(range(6)) and sorted(logged) == [1, 3, 5]
    for step, interval in {1: [0, 1], 3: [3], 5: [4, 5]}.items():
        for name in ("loss", "action_l1", "speed_l1"):
            mean = sum(seen[s][name] for s in interval) / len(interval)
            assert float(logged[step][f"train/{name}"]) == pytest.approx(mean, rel=1e-5), (step, name)


@pytest.mark.parametrize("stop", [True, False])
def test_forward_target_gradient_is_a_choice(frames_data, stop):
    torch.manual_seed(0)
    cfg = {**plugin_config("objective", "forward"), "forward_weight": 1.0, "stop_target_grad": stop}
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
    with pytest.raises(ConfigError, match=r"objective.speed_wieght: not a parameter of objective 'bc' "
                                         r"from distribution 'arl'; did you mean objective.speed_weight\?"):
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


# ---- tiny's grid pooling (encoder=tiny_grid, the cpu scale's encoder)

def test_tiny_grid_keeps_where_things_are(tmp_path):
    """Global pooling gives the same features to a bright patch on the left and the same
    patch on the right of an image (up to border effects); a 2 x 4 grid tells them apart,
    and its encoder reloads from what arl-train exports."""
    from arl.nn.load import load_encoder
    from arl.train.export import save_encoder

    torch.manual_seed(0)
    cfg = plugin_config("encoder", "tiny_grid")
    assert cfg["grid"] == [2, 4]
    grid = build_plugin("encoders", cfg).eval()
    flat = build_plugin("encoders", plugin_config("encoder", "tiny")).eval()
    left, right = torch.zeros(2, 1, 3, 88, 200, dtype=torch.uint8)
    left[0, :, 30:60, 20:60], right[0, :, 30:60, 140:180] = 255, 255
    with torch.no_grad():
        assert grid.image_features(left).shape == (1, 128 * 8)
        moved = (grid.image_features(left) - grid.image_features(right)).abs().max()
        same = (flat.image_features(left) - flat.image_features(right)).abs().max()
    assert moved > 10 * same
    save_encoder(grid, cfg, tmp_path)
    assert load_encoder(tmp_path / "encoder.pt").grid == (2, 4)


@pytest.mark.parametrize("grid", [[2], [0, 4], [2.5, 4], [True, 4]])
def test_a_bad_grid_is_one_line(grid):
    """The encoder's own check ([rows, columns] >= 1), or its signature's (whole numbers)."""
    import re

    with pytest.raises(ConfigError, match=rf"^encoder\.grid: must be .*whole numbers.*, not {re.escape(str(grid))}$"):
        build_plugin("encoders", {"name": "tiny", "grid": grid})
