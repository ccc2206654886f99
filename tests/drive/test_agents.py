"""The affordance agent's model mode, with a stand-in of arl.probe's AffordanceModel."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from arl.config import ConfigError
from arl.drive.agent import Agent, build_agent


class FakeModel:
    """AffordanceModel's predict interface: batch in, one array per affordance out."""

    calls: list = []
    affordances = [SimpleNamespace(name=n) for n in ("pedestrian_hazard", "vehicle_hazard", "red_light",
                                                       "relative_angle")]

    def predict(self, images, speed, command):
        FakeModel.calls.append((images.shape, images.dtype, speed.tolist(), command.tolist()))
        return {"pedestrian_hazard": np.array([0]), "vehicle_hazard": np.array([1]), "red_light": np.array([0]),
                "relative_angle": np.array([0.1], np.float32)}


def test_model_mode_drives_on_predictions(monkeypatch, gt_agent_cfg):
    import arl.probe.model

    loaded = []
    monkeypatch.setattr(arl.probe.model.AffordanceModel, "load", classmethod(lambda cls, d: loaded.append(d)
                                                                            or FakeModel()))
    agent = build_agent({**gt_agent_cfg, "affordances": "model", "model_ckpt": "runs/probe"})
    assert isinstance(agent, Agent) and agent.sensors == ["central"] and loaded == ["runs/probe"]
    obs = {"central": np.zeros((88, 200, 3), np.uint8), "speed": np.array([3.0], np.float32), "command": 2}
    truth = {"affordances": dict.fromkeys(("pedestrian_hazard", "vehicle_hazard", "red_light", "relative_angle"), 0)}
    action = agent.act(obs, truth)
    assert FakeModel.calls[-1] == ((1, 88, 200, 3), np.uint8, [3.0], [2])
    assert action.tolist() == [0.0, 0.0, 1.0]  # the predicted vehicle hazard, not the ground truth
    assert agent.last_affordances == {"pedestrian_hazard": 0, "vehicle_hazard": 1, "red_light": 0,
                                      "relative_angle": pytest.approx(0.1)}


def test_agent_config_errors_are_named(gt_agent_cfg):
    with pytest.raises(ConfigError, match="affordances: 'lidar' is not one of ground_truth, model"):
        build_agent({**gt_agent_cfg, "affordances": "lidar"})
    with pytest.raises(ConfigError, match="model_ckpt: affordances=model needs an arl-probe run folder"):
        build_agent({**gt_agent_cfg, "affordances": "model"})
    with pytest.raises(ConfigError, match="agent.lateral.kq: unknown key"):
        build_agent({**gt_agent_cfg, "lateral": {"kq": 1.0}})
    with pytest.raises(ConfigError, match="agent.gains: unknown key"):
        build_agent({**gt_agent_cfg, "gains": 1})


class NaNModel(FakeModel):
    def predict(self, images, speed, command):
        return {**super().predict(images, speed, command), "relative_angle": np.array([np.nan], np.float32)}


def test_an_affordance_model_that_predicts_nan_stops_the_agent(monkeypatch, gt_agent_cfg):
    import arl.probe.model
    from arl.drive.agent import AgentError

    monkeypatch.setattr(arl.probe.model.AffordanceModel, "load", classmethod(lambda cls, d: NaNModel()))
    agent = build_agent({**gt_agent_cfg, "affordances": "model", "model_ckpt": "runs/probe"})
    obs = {"central": np.zeros((88, 200, 3), np.uint8), "speed": np.array([3.0], np.float32), "command": 0}
    with pytest.raises(AgentError) as err:
        agent.act(obs, {})
    assert str(err.value) == ("agent affordances: the model runs/probe predicted relative_angle=nan, "
                              "not a finite number; it cannot drive on that")


def test_a_policy_that_outputs_nan_stops_the_agent():
    import torch

    from arl.config import build_plugin
    from arl.drive.agent import AgentError
    from arl.plugins.agents.end_to_end import PolicyAgent

    objective = build_plugin("objectives", {"name": "bc"}, build_plugin("encoders", {"name": "tiny"})).eval()
    with torch.no_grad():
        last = [m for m in objective.action_head.modules() if isinstance(m, torch.nn.Linear)][-1]
        last.bias[0] = float("nan")  # steer
    agent = PolicyAgent(objective, "the model runs/bc")
    obs = {"central": np.zeros((88, 200, 3), np.uint8), "speed": np.array([3.0], np.float32), "command": 0}
    with pytest.raises(AgentError, match=r"^agent end_to_end: the model runs/bc predicted steer=nan, not a finite "
                                         r"number; it cannot drive on that$"):
        agent.act(obs, {})


def test_agent_errors_are_one_line_in_the_commands(capsys):
    from arl.cli.errors import friendly_errors
    from arl.drive.agent import AgentError

    with pytest.raises(SystemExit) as exit_:
        with friendly_errors():
            raise AgentError("agent x: the model m predicted steer=nan")
    assert exit_.value.code == 2
    assert capsys.readouterr().err == "error: agent x: the model m predicted steer=nan\n"


def test_a_repeated_input_is_answered_without_the_model(monkeypatch, gt_agent_cfg):
    """A standing car in an empty street sees one picture for many frames: the model runs
    once per distinct (picture, speed, command), and each frame gets the same affordances."""
    import arl.probe.model

    monkeypatch.setattr(arl.probe.model.AffordanceModel, "load", classmethod(lambda cls, d: FakeModel()))
    agent = build_agent({**gt_agent_cfg, "affordances": "model", "model_ckpt": "runs/probe"})
    picture = np.zeros((88, 200, 3), np.uint8)
    other = picture.copy()
    other[40, 100, 1] = 1
    inputs = [(picture, 0.0, 0), (picture, 0.0, 0), (picture, 0.0, 0), (other, 0.0, 0), (other, 0.0, 0),
              (other, 0.1, 0), (other, 0.1, 2), (picture, 0.0, 0)]
    FakeModel.calls.clear()
    answers = [agent.affordances({"central": p, "speed": np.array([v], np.float32), "command": c}, {})
               for p, v, c in inputs]
    assert [(speed, command) for _, _, speed, command in FakeModel.calls] == [
        ([0.0], [0]), ([0.0], [0]), ([pytest.approx(0.1)], [0]), ([pytest.approx(0.1)], [2]), ([0.0], [0])]
    assert all(a == answers[0] for a in answers)
    answers[0]["vehicle_hazard"] = 7  # a caller's change does not reach the kept answer
    assert agent.affordances({"central": picture, "speed": np.array([0.0], np.float32), "command": 0},
                             {})["vehicle_hazard"] == 1
    agent.reset()  # a new episode asks the model again
    agent.affordances({"central": picture, "speed": np.array([0.0], np.float32), "command": 0}, {})
    assert len(FakeModel.calls) == 6


def test_the_end_to_end_policy_answers_a_repeated_input_once():
    from arl.config import build_plugin
    from arl.plugins.agents.end_to_end import PolicyAgent

    objective = build_plugin("objectives", {"name": "bc"}, build_plugin("encoders", {"name": "tiny"})).eval()
    agent, runs = PolicyAgent(objective), []
    objective.action_head.register_forward_hook(lambda *_: runs.append(1))
    obs = {"central": np.zeros((88, 200, 3), np.uint8), "speed": np.array([0.0], np.float32), "command": 0}
    first, second = agent.act(obs, {}), agent.act(obs, {})
    assert len(runs) == 1 and np.array_equal(first, second)
    assert np.array_equal(first, agent.action(obs)) and len(runs) == 2
