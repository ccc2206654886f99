"""Every selected objective from its own config: a few steps move the encoder's trunk.

Objectives are trained with the smallest installed encoder; ``-m slow`` adds every
encoder and a short arl-train run of each objective (Trainer, checkpoint, export).
"""

import pytest
import torch

from arl.config import ConfigError, build_plugin
from arl.registry import registry
from arl.testing.compose import plugin_config, stage_config
from arl.testing.steps import train_steps
from arl.train.run import run

pytestmark = pytest.mark.filterwarnings("ignore:You are trying to `self.log\\(\\)`")


def _objective(objective_name, encoder_name):
    encoder = build_plugin("encoders", plugin_config("encoder", encoder_name))
    try:
        return build_plugin("objectives", plugin_config("objective", objective_name), encoder)
    except (ConfigError, ValueError, FileNotFoundError) as exc:
        assert "\n" not in str(exc), "a refusal is one line"
        pytest.skip(f"objective '{objective_name}' refuses encoder '{encoder_name}': {exc}")


def _trains(objective, data):
    if not objective.trains:  # an export-only baseline: its encoder is all it gives
        assert len(objective.encoder.state_dict()) > 0
        return
    losses, changed = train_steps(objective, data, steps=3, batch_size=8)
    assert len(losses) == 3
    trunk = [k for k in changed if not k.startswith(("speed_mlp", "command_mlp", "join"))]
    assert trunk, "the image trunk received no gradient"


def test_objective_trains_an_encoder(objective_name, smallest_encoder, frames_data):
    _trains(_objective(objective_name, smallest_encoder), frames_data)


@pytest.mark.slow
@pytest.mark.parametrize("encoder", registry("encoders").names())
def test_objective_trains_every_encoder(objective_name, encoder, frames_data):
    _trains(_objective(objective_name, encoder), frames_data)


@pytest.mark.slow
def test_objective_through_arl_train(objective_name, smallest_encoder, frames_data, tmp_path):
    _objective(objective_name, smallest_encoder)  # skips what refuses the encoder
    cfg = stage_config("train", tmp_path, f"objective={objective_name}", f"encoder={smallest_encoder}",
                       f"data.train={frames_data}", "debug=default", "trainer.max_steps=2")
    result = run(cfg, tmp_path)
    assert (tmp_path / "encoder.pt").exists() and (tmp_path / "encoder.yaml").exists()
    state = torch.load(tmp_path / "encoder.pt", weights_only=True)
    assert state and all(isinstance(v, torch.Tensor) for v in state.values())
    assert result["steps"] in (0, 2)
