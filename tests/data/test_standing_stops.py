"""tools/standing_stops.py: the stop labels of standing frames against moving ones."""

from __future__ import annotations

from tool_helpers import load_tool


def _meta(speed: float, **positive) -> dict:
    aff = {"pedestrian_hazard": 0, "vehicle_hazard": 0, "red_light": 0, "relative_angle": 0.0}
    return {"speed": speed, "affordances": {**aff, **positive}}


def test_standing_and_moving_frames_are_counted_apart():
    tool = load_tool("standing_stops")
    counts = tool.count([_meta(0.0, red_light=1), _meta(0.2, vehicle_hazard=1, red_light=1), _meta(0.4),
                         _meta(5.0), _meta(6.0, pedestrian_hazard=1)])
    assert counts["standing"] == {"frames": 3, "stop": 2, "pedestrian_hazard": 0, "vehicle_hazard": 1, "red_light": 2}
    assert counts["moving"] == {"frames": 2, "stop": 1, "pedestrian_hazard": 1, "vehicle_hazard": 0, "red_light": 0}
    assert tool.line("x", counts) == ("| x | 2 of 3 standing frames (67 %) | 1 of 2 moving frames (50 %) | "
                                      "pedestrian_hazard 0, vehicle_hazard 1, red_light 2 |")
