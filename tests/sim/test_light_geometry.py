"""Where the signal heads stand: the red-light label has to leave a car room to stop.

The label is the reference's (a red light < 10 m from the car's centre, 50 deg ahead, on
the right), and a driver on affordances brakes when it comes on. Where it comes on is
set by where the head stands (arl.sim.road.layout): on every signalised approach of
both towns, a car at 20 km/h braking at full force from the frame the label comes on
must stop short of the line, and a car waiting at the line must still have it on.
"""

import math

import numpy as np
import pytest

from arl.sim import labels as L
from arl.sim.ego import B_MAX, LENGTH, TARGET_SPEED
from arl.sim.render.boxes import HEAD_SIZE
from arl.sim.render.rig import CameraRig, CameraSpec
from arl.sim.road.layout import LIGHT_HEAD_M
from arl.sim.scene import RED
from arl.sim.world import World

MARGIN_M = 1.5  # room left before the line: about 5 frames of 20 km/h at 20 fps


def _approaches(rm) -> list[int]:
    lanes = [lane for lane in range(len(rm.is_connector)) if not rm.is_connector[lane] and rm.lane_approach[lane] >= 0]
    assert lanes
    return lanes


def _label_on(rm, lane, s, red):
    x, y, yaw = rm.paths.pose1(lane, s)
    return L.red_light(L.light_ahead((x, y, yaw), lane, np.where(rm.is_connector, -1, rm.lane_approach),
                                     rm.light_poles), red)


@pytest.mark.parametrize("town", ["town01", "town02"])
def test_the_red_label_leaves_room_to_stop_and_holds_at_the_line(town):
    rm = World(town, "empty").rm
    red = np.full(len(rm.light_poles), RED, np.int8)
    approaches = _approaches(rm)
    braking = TARGET_SPEED ** 2 / (2 * B_MAX)
    for lane in approaches:
        line = rm.stop_s(lane)  # the car's front stops 0.3 m short of it (arl.sim.ego.Expert)
        waiting = line - 0.3 - LENGTH / 2
        assert _label_on(rm, lane, waiting, red), (town, lane)
        # the centre's position where the label first comes on, in 5 cm steps
        s = next(s for s in np.arange(max(0.0, line - 20.0), waiting, 0.05) if _label_on(rm, lane, s, red))
        room = line - (s + LENGTH / 2)
        assert room >= braking + MARGIN_M, (town, lane, room)


@pytest.mark.parametrize("town", ["town01", "town02"])
def test_a_car_waiting_at_the_line_sees_the_whole_head(town):
    """The label is never set on a frame where the light cannot be seen: at the line the
    head's top and bottom lie inside the central camera's picture, on every approach."""
    rig = CameraRig(CameraSpec())
    rm = World(town, "empty").rm
    for lane in _approaches(rm):
        x, y, yaw = rm.paths.pose1(lane, rm.stop_s(lane) - 0.3 - LENGTH / 2)
        px, py = rm.light_poles[rm.lane_approach[lane], :2]
        fwd = (px - x) * math.cos(yaw) + (py - y) * math.sin(yaw)
        left = -(px - x) * math.sin(yaw) + (py - y) * math.cos(yaw)
        rows_cols = rig.project(np.array([[fwd, left, LIGHT_HEAD_M], [fwd, left, LIGHT_HEAD_M - HEAD_SIZE[2]]]))
        assert np.all(rows_cols[:, 0] >= 0) and np.all(rows_cols[:, 0] < CameraSpec.height), (town, lane, rows_cols)
        assert np.all(rows_cols[:, 1] >= 0) and np.all(rows_cols[:, 1] < CameraSpec.width), (town, lane, rows_cols)
