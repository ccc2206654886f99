"""tools/psi_sensitivity.py: the ground-truth driver with a perturbed relative angle."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from tool_helpers import load_tool


@pytest.fixture(scope="module")
def tool():
    return load_tool("psi_sensitivity")


def _params(gt_agent_cfg):
    return {k: v for k, v in gt_agent_cfg.items() if k not in ("name", "affordances", "model_ckpt")}


def test_bias_is_added_and_noise_repeats_per_episode(tool, gt_agent_cfg):
    info = {"affordances": {"relative_angle": 0.1, "pedestrian_hazard": 0, "vehicle_hazard": 0, "red_light": 0}}
    biased = tool.PerturbedPsiAgent(bias_deg=2.0, **_params(gt_agent_cfg))
    assert biased.sensors == [] and biased.affordances({}, info)["relative_angle"] == pytest.approx(
        0.1 + math.radians(2.0))
    assert info["affordances"]["relative_angle"] == 0.1  # the truth is left alone
    draws = []
    for _ in range(2):
        noisy = tool.PerturbedPsiAgent(noise_deg=3.0, **_params(gt_agent_cfg))
        noisy.reset()
        draws.append([noisy.affordances({}, info)["relative_angle"] for _ in range(50)])
    assert draws[0] == draws[1]
    assert 0.5 * math.radians(3.0) < float(np.std(draws[0])) < 1.5 * math.radians(3.0)


def test_a_biased_psi_settles_beside_the_centre_line(tool, monkeypatch):
    """The finding the tool reports: a bias on the angle to the point ahead moves the car
    sideways by about 5 m * tan(bias), to the side the bias says the route lies on."""
    monkeypatch.setattr(tool, "GRID", [(0.0, 0.0), (5.0, 0.0), (-5.0, 0.0), (0.0, 3.0)])
    straight, right, left, noisy = tool.perturbed_driving("town01", "empty", routes=1, max_route_m=150.0)
    assert all(r["success_rate"] == 100 for r in (straight, right, left, noisy))
    shift = 5.0 * math.tan(math.radians(5.0))
    assert abs(straight["mean_offset_m"]) < 0.1 and abs(noisy["mean_offset_m"]) < 0.1
    assert right["mean_offset_m"] == pytest.approx(shift, abs=0.2) and left["mean_offset_m"] == pytest.approx(
        -shift, abs=0.2)


class StraightAhead:
    """A stand-in arl-probe model: no hazard, psi 0.05 rad whatever it sees."""

    affordances = [SimpleNamespace(name=n) for n in ("pedestrian_hazard", "vehicle_hazard", "red_light",
                                                       "relative_angle")]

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
