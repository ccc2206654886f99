"""tools/drive_diagnosis.py: what a learned driver predicted on the frames it drove."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from tool_helpers import load_tool

NAMES = ("pedestrian_hazard", "vehicle_hazard", "red_light", "relative_angle")

@pytest.fixture(scope="module")
def tool():
    return load_tool("drive_diagnosis")


class Constant:
    """A stand-in arl-probe model: the same affordances whatever it sees."""

    affordances = [SimpleNamespace(name=n) for n in NAMES]

    def __init__(self, red_light: int):
        self.red_light = red_light

    def predict(self, images, speed, command):
        return {"pedestrian_hazard": np.array([0]), "vehicle_hazard": np.array([0]),
                "red_light": np.array([self.red_light]), "relative_angle": np.array([0.0], np.float32)}


def _diagnose(tool, monkeypatch, red_light: int, **kw):
    import arl.probe.model

    monkeypatch.setattr(arl.probe.model.AffordanceModel, "load", classmethod(lambda cls, d: Constant(red_light)))
    return tool.diagnose("runs/stand_in", "town01", "empty", "train", routes=1, **kw)


def test_a_red_light_always_predicted_holds_the_car_at_its_spawn_point(tool, monkeypatch):
    (row,) = _diagnose(tool, monkeypatch, red_light=1, max_route_m=40.0, max_steps=60)
    assert row["outcome"] == "timeout" and row["frames"] == 60 and row["completion"] < 1
    # standing from the first frames on, each of them a false stop for red light alone
    assert row["stopped_frames"] > 40
    assert row["false_stop_frames"] == {"pedestrian_hazard": 0, "vehicle_hazard": 0,
                                        "red_light": row["stopped_frames"]}
    assert row["false_stop_frames_if_moving"] == row["false_stop_frames"]  # the stand-in ignores the speed
    assert row["on_policy"]["red_light"]["fp"] == 60 and row["on_policy"]["red_light"]["tp"] == 0


def test_the_rates_and_the_page_count_what_was_measured(tool):
    # 10 frames: 3 true positives, 2 missed, 1 false positive, so 4 true negatives
    assert tool.rates([({"tp": 3, "fp": 1, "fn": 2}, 10)]) == "20.0 / 60.0"
    assert tool.rates([({"tp": 0, "fp": 5, "fn": 0}, 5)]) == "100.0 / –"
    row = {"model": "runs/probe/m/seed0", "town": "town01", "route": 0, "weather": "clear_noon", "outcome": "success",
           "completion": 99.4, "frames": 10,
           "stopped_frames": 2, "false_stop_frames": {"pedestrian_hazard": 0, "vehicle_hazard": 1, "red_light": 0},
           "false_stop_frames_if_moving": {"pedestrian_hazard": 0, "vehicle_hazard": 0, "red_light": 0},
           "red_crossed_seen": 1, "red_crossed_missed": 2,
           "on_policy": {k: {"tp": 1, "fp": 0, "fn": 1} for k in tool.BINARY}}
    text = tool.to_markdown([row], "cmd", 1.0, "town01")
    assert "| m | town01 | 0 | clear_noon | success | 99 | 10 | 2 | 0 / 1 / 0 | 0 / 0 / 0 | 1 / 2 |" in text
    assert "| m | town01 | 0.0 / 50.0 | 0.0 / 50.0 | 0.0 / 50.0 |" in text


def test_a_borrowed_look_repaints_the_town_and_names_it_in_the_rows(tool, monkeypatch):
    from arl.config import ConfigError
    from arl.sim.render.palette import PALETTES

    spec = tool.town_with_look("town02", "town01:road,buildings")
    plain = tool.town_with_look("town02", None)
    assert (spec.xs, spec.ys, spec.removed, spec.traffic) == (plain.xs, plain.ys, plain.removed, plain.traffic)
    assert spec.style.ground[1] == PALETTES["town01"].ground[1] and spec.style.ground[0] == PALETTES["town02"].ground[0]
    assert spec.style.buildings == PALETTES["town01"].buildings
    with pytest.raises(ConfigError, match="is not DONOR:PART"):
        tool.town_with_look("town02", "town01")
    (row,) = _diagnose(tool, monkeypatch, red_light=1, max_route_m=40.0, max_steps=10, look="town02:all")
    assert row["town"] == "town01 (town02:all)" and row["frames"] == 10
