"""Affordance labels on hand-built scenes, against the reference definitions."""

import math

import numpy as np
import pytest

from arl.sim import labels as L
from arl.sim.ego import EgoCar
from arl.sim.scene import GREEN, RED


@pytest.fixture(scope="module")
def straight(rm01):
    """A long straight road lane, its opposite lane, and the ego 20 m into it."""
    rm = rm01
    e = int(np.argmax(rm.edge_len))
    lane, opposite = (int(v) for v in rm.edge_lanes[e])
    x, y, yaw = rm.paths.pose1(lane, 20.0)
    return rm, lane, opposite, (x, y, yaw)


def _at(rm, lane, s, lat=0.0):
    x, y, _ = rm.paths.pose1(lane, s, lat)
    return np.array([x]), np.array([y])


def test_pedestrian_hazard_distance_and_lane(straight):
    rm, lane, opposite, ego = straight
    assert L.pedestrian_hazard(rm.paths, [lane], ego, *_at(rm, lane, 29.0)) == 1  # 9 m ahead
    assert L.pedestrian_hazard(rm.paths, [lane], ego, *_at(rm, lane, 31.0)) == 0  # 11 m ahead
    assert L.pedestrian_hazard(rm.paths, [lane], ego, *_at(rm, lane, 15.0)) == 0  # behind
    # on the sidewalk beside the lane: 5 m from the centreline, 3.25 m from the lane centre
    assert L.pedestrian_hazard(rm.paths, [lane], ego, *_at(rm, lane, 25.0, -3.25)) == 0
    # in the opposite lane (3.5 m to the left)
    assert L.pedestrian_hazard(rm.paths, [lane], ego, *_at(rm, lane, 25.0, 3.5)) == 0
    # on the lane's edge, still within 2 m of its centre line
    assert L.pedestrian_hazard(rm.paths, [lane], ego, *_at(rm, lane, 25.0, -1.9)) == 1


def test_pedestrian_hazard_follows_the_lane_into_the_junction(rm01):
    rm = rm01
    lane = int(rm.approach_lane[0])
    nxt = int(rm.succ[lane, 0])
    ego = rm.paths.pose1(lane, rm.paths.length[lane] - 3.0)
    ped = rm.paths.pose1(nxt, 4.0)
    args = (ego, np.array([ped[0]]), np.array([ped[1]]))
    assert L.pedestrian_hazard(rm.paths, [lane], *args) == 0
    assert L.pedestrian_hazard(rm.paths, [lane, nxt], *args) == 1


def test_vehicle_hazard(straight):
    rm, lane, opposite, ego = straight
    def veh(l, s):
        x, y = _at(rm, l, s)
        return x, y, np.array([l])
    assert L.vehicle_hazard(ego, [lane], *veh(lane, 28.0)) == 1
    assert L.vehicle_hazard(ego, [lane], *veh(lane, 31.0)) == 0  # 11 m
    assert L.vehicle_hazard(ego, [lane], *veh(lane, 14.0)) == 0  # behind
    s_opp = rm.paths.length[opposite] - 25.0  # 5 m ahead of the ego, oncoming lane
    assert np.hypot(*(np.ravel(_at(rm, opposite, s_opp)) - ego[:2])) < 10
    assert L.vehicle_hazard(ego, [lane], *veh(opposite, s_opp)) == 0
    assert L.vehicle_hazard(ego, [], *veh(lane, 28.0)) == 0  # off the road: no lane


def test_vehicle_hazard_follows_the_lane_past_the_junction(rm01):
    rm = rm01
    lane = int(rm.approach_lane[0])
    connector = int(rm.succ[lane, 0])
    ego = rm.paths.pose1(connector, rm.paths.length[connector] - 2.0)
    exit_lane = int(rm.succ[connector, 0])
    car = rm.paths.pose1(exit_lane, 4.0)
    args = (np.array([car[0]]), np.array([car[1]]), np.array([exit_lane]))
    assert L.vehicle_hazard(ego, [connector], *args) == 0
    assert L.vehicle_hazard(ego, [connector, exit_lane], *args) == 1


def test_red_light_only_for_the_ego_approach(rm01):
    rm = rm01
    lane_light = np.where(rm.is_connector, -1, rm.lane_approach)
    a = 0
    lane = int(rm.approach_lane[a])
    other = int(np.nonzero((rm.approach_junction == rm.approach_junction[a]) & (np.arange(len(rm.approach_lane)) != a))[0][0])
    ego = rm.paths.pose1(lane, rm.stop_s(lane) - 1.0)  # waiting at the line; the head is ~6 m ahead
    state = np.full(len(rm.approach_lane), GREEN, np.int8)
    state[other] = RED  # the crossing approach is red, ours green
    assert L.red_light(ego, lane, lane_light, rm.light_poles, state) == 0
    state[a] = RED
    assert L.red_light(ego, lane, lane_light, rm.light_poles, state) == 1
    far = rm.paths.pose1(lane, rm.stop_s(lane) - 7.0)
    assert L.red_light(far, lane, lane_light, rm.light_poles, state) == 0  # > 10 m
    turned = (ego[0], ego[1], ego[2] + math.radians(70))  # light no longer within 50 deg
    assert L.red_light(turned, lane, lane_light, rm.light_poles, state) == 0
    # the pole stands on the right: mirrored to the left, it must not count
    ex, ey, yaw = ego
    px, py = rm.light_poles[a, :2]
    lon = (px - ex) * math.cos(yaw) + (py - ey) * math.sin(yaw)
    lat = -(px - ex) * math.sin(yaw) + (py - ey) * math.cos(yaw)
    assert lat < 0
    mirrored = rm.light_poles.copy()
    mirrored[a, 0] = ex + lon * math.cos(yaw) + lat * math.sin(yaw)
    mirrored[a, 1] = ey + lon * math.sin(yaw) - lat * math.cos(yaw)
    assert L.red_light(ego, lane, lane_light, mirrored, state) == 0


@pytest.mark.parametrize("offset", [0.1, -0.1, 0.5, -2.0, 3.0])
def test_relative_angle_sign(offset):
    """psi > 0 when the nose points right of the lane (car yaw smaller, CCW frame)."""
    lane_yaw = 1.2
    psi = L.relative_angle(lane_yaw, lane_yaw - offset)
    assert psi == pytest.approx(offset)
    assert -math.pi <= L.relative_angle(3.0, -3.0) <= math.pi


def test_positive_steer_turns_right_and_psi_grows():
    car = EgoCar(0.0, 0.0, 0.0, 5.0)
    for _ in range(20):
        car.step(0.5, 0.3, 0.0, 0.05)
    assert car.yaw < -0.1 and car.y < 0  # turned clockwise, i.e. to the right
    assert L.relative_angle(0.0, car.yaw) > 0  # its nose now points right of an eastward lane


def test_collision_geometry():
    box = (0.0, 0.0, 0.0, 2.25, 0.95)
    others = np.array([[4.0, 0.0, 0.0, 2.25, 0.95],   # overlapping from behind/ahead
                       [5.0, 0.0, 0.0, 2.25, 0.95],   # 0.5 m clear
                       [0.0, 2.2, 0.0, 2.25, 0.95],   # side by side, 0.3 m clear
                       [3.2, 2.0, math.pi / 4, 2.25, 0.95]])  # rotated, corner overlapping
    assert L.obb_overlap(box, others).tolist() == [True, False, False, True]
    assert L.hits_pedestrian(box, np.array([2.4]), np.array([0.0]))
    assert not L.hits_pedestrian(box, np.array([2.7]), np.array([0.0]))
    solid = np.zeros((100, 100), bool)
    solid[50:, :] = True
    assert L.hits_static((10.0, 10.0, 0.0, 2.25, 0.95), solid, 0.0, 0.0, 0.25) is False
    assert L.hits_static((10.0, 12.0, 0.0, 2.25, 0.95), solid, 0.0, 0.0, 0.25) is True


def test_lookahead_angle_answers_to_the_offset_that_psi_ignores(straight):
    rm, lane, _, (x, y, yaw) = straight
    tx, ty, _ = rm.paths.pose1(lane, 20.0 + L.LOOKAHEAD_M)
    for lat in (-0.5, 0.5):  # right of the centre line, then left; parallel to it
        cx, cy, cyaw = rm.paths.pose1(lane, 20.0, lat)
        assert L.relative_angle(yaw, cyaw) == pytest.approx(0.0, abs=1e-9)
        expected = -math.copysign(math.atan(0.5 / L.LOOKAHEAD_M), lat)  # the point ahead lies back across
        assert L.lookahead_angle((cx, cy, cyaw), tx, ty) == pytest.approx(expected, abs=1e-6)
    # on the centre line, the nose turned 0.1 rad left: both angles say the same
    assert L.lookahead_angle((x, y, yaw + 0.1), tx, ty) == pytest.approx(L.relative_angle(yaw, yaw + 0.1))


def test_world_labels_carry_the_lookahead_angle():
    from arl.drive.episode import make_env

    env = make_env("town01", "empty")
    _, info = env.reset(seed=3)
    angle = info["labels"]["lookahead_angle"]
    assert isinstance(angle, float) and abs(angle) < 0.5
    assert "lookahead_angle" not in info["affordances"]  # not a fifth affordance
