"""tools/psi_sensitivity.py: the ground-truth driver with a perturbed relative angle."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from arl import registry
from arl.drive.benchmark import Condition, run_conditions

TOOL = Path(__file__).parents[2] / "tools" / "psi_sensitivity.py"


@pytest.fixture(scope="module")
def tool():
    spec = importlib.util.spec_from_file_location("psi_sensitivity", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def agent_cls(tool):
    agents = registry.registry("agents")
    agents.register("perturbed_psi_test", tool.PerturbedPsiAgent)
    yield tool.PerturbedPsiAgent
    agents.unregister("perturbed_psi_test")


def _params(gt_agent_cfg):
    return {k: v for k, v in gt_agent_cfg.items() if k not in ("name", "affordances", "model_ckpt")}


def test_bias_is_added_and_noise_repeats_per_episode(agent_cls, gt_agent_cfg):
    info = {"affordances": {"relative_angle": 0.1, "pedestrian_hazard": 0, "vehicle_hazard": 0, "red_light": 0},
            "labels": {"relative_angle": 0.1, "lookahead_angle": -0.3}}
    biased = agent_cls(bias_deg=2.0, **_params(gt_agent_cfg))
    assert biased.sensors == [] and biased.affordances({}, info)["relative_angle"] == pytest.approx(
        0.1 + math.radians(2.0))
    draws = []
    for _ in range(2):
        noisy = agent_cls(noise_deg=3.0, **_params(gt_agent_cfg))
        noisy.reset()
        draws.append([noisy.affordances({}, info)["relative_angle"] for _ in range(50)])
    assert draws[0] == draws[1]
    lookahead = agent_cls(bias_deg=1.0, angle="lookahead_angle", **_params(gt_agent_cfg))
    assert lookahead.affordances({}, info)["relative_angle"] == pytest.approx(-0.3 + math.radians(1.0))
    with pytest.raises(ValueError, match="angle: 'yaw' is not one of relative_angle, lookahead_angle"):
        agent_cls(angle="yaw", **_params(gt_agent_cfg))
    assert 0.5 * math.radians(3.0) < float(np.std(draws[0])) < 1.5 * math.radians(3.0)


def test_a_biased_psi_drives_off_the_lane_and_a_biased_lookahead_does_not(agent_cls, gt_agent_cfg):
    """The finding the tool reports: zero-mean noise is harmless, a constant bias on psi
    is not, the same bias on the look-ahead angle is."""
    conditions = [Condition(agent={**_params(gt_agent_cfg), "name": "perturbed_psi_test", "bias_deg": b,
                                   "noise_deg": n, "angle": angle},
                            town="town01", traffic="empty", weather="clear_noon", routes=[0], max_route_m=300.0)
                  for angle, b, n in (("relative_angle", 0.0, 3.0), ("relative_angle", 2.0, 0.0),
                                      ("lookahead_angle", 2.0, 0.0))]
    noisy, biased, lookahead = run_conditions(conditions, workers=1)
    assert noisy[0].outcome == "success" and lookahead[0].outcome == "success"
    assert biased[0].outcome in ("off_route", "collision_static") and biased[0].completion < 60


class StraightAhead:
    """A stand-in arl-probe model: no hazard, psi 0.05 rad whatever it sees."""

    def predict(self, images, speed, command):
        assert images.shape == (1, 88, 200, 3)
        return {"pedestrian_hazard": np.array([0]), "vehicle_hazard": np.array([0]), "red_light": np.array([0]),
                "relative_angle": np.array([0.05], np.float32)}


def test_model_errors_are_predicted_minus_true_psi_while_driving(tool, monkeypatch):
    import arl.probe.model

    monkeypatch.setattr(arl.probe.model.AffordanceModel, "load", classmethod(lambda cls, d: StraightAhead()))
    (row,) = tool.model_errors(["runs/stand_in"], "town01", "empty", routes=1, max_route_m=40.0)
    assert row["model"] == "runs/stand_in" and row["route"] == 0 and row["frames"] > 60
    # the car starts aligned with its lane and the controller turns it against the constant
    # 0.05 rad it is told: the true psi goes negative, so the error is at least 0.05 rad
    assert row["first_s_mean_deg"] > math.degrees(0.05) - 0.5
    assert row["mae_deg"] >= abs(row["mean_deg"]) and row["outcome"] != "success"
