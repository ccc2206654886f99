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


def _pedestrian(paths, lanes, ego, px, py) -> int:
    return L.hazard(L.pedestrian_distance(paths, lanes, ego, px, py))


def _vehicle(ego, lanes, vx, vy, vlane) -> int:
    return L.hazard(L.vehicle_distance(ego, lanes, vx, vy, vlane))


def _red(ego, lane, lane_light, poles, state) -> int:
    return L.red_light(L.light_ahead(ego, lane, lane_light, poles), state)


def test_pedestrian_hazard_distance_and_lane(straight):
    rm, lane, opposite, ego = straight
    assert _pedestrian(rm.paths, [lane], ego, *_at(rm, lane, 29.0)) == 1  # 9 m ahead
    assert _pedestrian(rm.paths, [lane], ego, *_at(rm, lane, 31.0)) == 0  # 11 m ahead
    assert _pedestrian(rm.paths, [lane], ego, *_at(rm, lane, 15.0)) == 0  # behind
    # on the sidewalk beside the lane: 5 m from the centreline, 3.25 m from the lane centre
    assert _pedestrian(rm.paths, [lane], ego, *_at(rm, lane, 25.0, -3.25)) == 0
    # in the opposite lane (3.5 m to the left)
    assert _pedestrian(rm.paths, [lane], ego, *_at(rm, lane, 25.0, 3.5)) == 0
    # on the lane's edge, still within 2 m of its centre line
    assert _pedestrian(rm.paths, [lane], ego, *_at(rm, lane, 25.0, -1.9)) == 1


def test_pedestrian_hazard_follows_the_lane_into_the_junction(rm01):
    rm = rm01
    lane = int(rm.approach_lane[0])
    nxt = int(rm.succ[lane, 0])
    ego = rm.paths.pose1(lane, rm.paths.length[lane] - 3.0)
    ped = rm.paths.pose1(nxt, 4.0)
    args = (ego, np.array([ped[0]]), np.array([ped[1]]))
    assert _pedestrian(rm.paths, [lane], *args) == 0
    assert _pedestrian(rm.paths, [lane, nxt], *args) == 1


def test_vehicle_hazard(straight):
    rm, lane, opposite, ego = straight
    def veh(ln, s):
        x, y = _at(rm, ln, s)
        return x, y, np.array([ln])
    assert _vehicle(ego, [lane], *veh(lane, 28.0)) == 1
    assert _vehicle(ego, [lane], *veh(lane, 31.0)) == 0  # 11 m
    assert _vehicle(ego, [lane], *veh(lane, 14.0)) == 0  # behind
    s_opp = rm.paths.length[opposite] - 25.0  # 5 m ahead of the ego, oncoming lane
    assert np.hypot(*(np.ravel(_at(rm, opposite, s_opp)) - ego[:2])) < 10
    assert _vehicle(ego, [lane], *veh(opposite, s_opp)) == 0
    assert _vehicle(ego, [], *veh(lane, 28.0)) == 0  # off the road: no lane


def test_vehicle_hazard_follows_the_lane_past_the_junction(rm01):
    rm = rm01
    lane = int(rm.approach_lane[0])
    connector = int(rm.succ[lane, 0])
    ego = rm.paths.pose1(connector, rm.paths.length[connector] - 2.0)
    exit_lane = int(rm.succ[connector, 0])
    car = rm.paths.pose1(exit_lane, 4.0)
    args = (np.array([car[0]]), np.array([car[1]]), np.array([exit_lane]))
    assert _vehicle(ego, [connector], *args) == 0
    assert _vehicle(ego, [connector, exit_lane], *args) == 1


def test_red_light_only_for_the_ego_approach(rm01):
    rm = rm01
    lane_light = np.where(rm.is_connector, -1, rm.lane_approach)
    a = 0
    lane = int(rm.approach_lane[a])
    other = int(np.nonzero((rm.approach_junction == rm.approach_junction[a])
                           & (np.arange(len(rm.approach_lane)) != a))[0][0])
    ego = rm.paths.pose1(lane, rm.stop_s(lane) - 1.0)  # waiting at the line; the head is ~6 m ahead
    state = np.full(len(rm.approach_lane), GREEN, np.int8)
    state[other] = RED  # the crossing approach is red, ours green
    assert _red(ego, lane, lane_light, rm.light_poles, state) == 0
    state[a] = RED
    assert _red(ego, lane, lane_light, rm.light_poles, state) == 1
    far = rm.paths.pose1(lane, rm.stop_s(lane) - 7.0)
    assert _red(far, lane, lane_light, rm.light_poles, state) == 0  # > 10 m
    turned = (ego[0], ego[1], ego[2] + math.radians(70))  # light no longer within 50 deg
    assert _red(turned, lane, lane_light, rm.light_poles, state) == 0
    # the pole stands on the right: mirrored to the left, it must not count
    ex, ey, yaw = ego
    px, py = rm.light_poles[a, :2]
    lon = (px - ex) * math.cos(yaw) + (py - ey) * math.sin(yaw)
    lat = -(px - ex) * math.sin(yaw) + (py - ey) * math.cos(yaw)
    assert lat < 0
    mirrored = rm.light_poles.copy()
    mirrored[a, 0] = ex + lon * math.cos(yaw) + lat * math.sin(yaw)
    mirrored[a, 1] = ey + lon * math.sin(yaw) - lat * math.cos(yaw)
    assert _red(ego, lane, lane_light, mirrored, state) == 0


def test_distance_labels_are_the_nearest_and_the_hazards_read_them_at_10_m(straight):
    rm, lane, opposite, ego = straight
    px, py = (np.concatenate(v) for v in zip(_at(rm, lane, 36.0), _at(rm, lane, 33.0), _at(rm, lane, 45.0)))
    assert L.pedestrian_distance(rm.paths, [lane], ego, px, py) == pytest.approx(13.0)  # 40 m: beyond range
    assert L.pedestrian_distance(rm.paths, [lane], ego, *_at(rm, lane, 41.0)) is None
    vx, vy = _at(rm, lane, 28.0)
    assert L.vehicle_distance(ego, [lane], vx, vy, np.array([lane])) == pytest.approx(8.0)
    assert L.vehicle_distance(ego, [lane], vx, vy, np.array([opposite])) is None
    assert (L.hazard(None), L.hazard(9.99), L.hazard(10.0)) == (0, 1, 0)


def test_light_ahead_gives_the_ego_lane_light_its_distance_and_state(rm01):
    rm = rm01
    lane_light = np.where(rm.is_connector, -1, rm.lane_approach)
    lane = int(rm.approach_lane[0])
    near = rm.paths.pose1(lane, rm.stop_s(lane) - 1.0)
    k, d, in_cone, right = L.light_ahead(near, lane, lane_light, rm.light_poles)
    assert k == 0 and d < L.HAZARD_M and in_cone and right
    far = rm.paths.pose1(lane, rm.stop_s(lane) - 12.0)
    assert L.HAZARD_M < L.light_ahead(far, lane, lane_light, rm.light_poles)[1] < L.RANGE_M
    assert L.light_ahead(far, -1, lane_light, rm.light_poles) is None  # off every lane
    turned = (near[0], near[1], near[2] + math.pi)
    assert L.light_ahead(turned, lane, lane_light, rm.light_poles) is None  # behind the car


@pytest.mark.parametrize("offset", [0.1, -0.1, 0.5, -2.0, 3.0])
def test_lane_angle_sign(offset):
    """lane_angle > 0 when the lane points right of the nose (lane yaw smaller, CCW frame)."""
    lane_yaw = 1.2
    assert L.lane_angle(lane_yaw - offset, lane_yaw) == pytest.approx(offset)
    assert -math.pi <= L.lane_angle(3.0, -3.0) < math.pi


def test_positive_steer_turns_right_towards_a_point_with_positive_psi():
    car = EgoCar(0.0, 0.0, 0.0, 5.0)
    target = (10.0, -3.0)  # ahead and to the right of an eastward car
    psi0 = L.relative_angle((car.x, car.y, car.yaw), *target)
    assert psi0 > 0
    for _ in range(20):
        car.step(0.5, 0.3, 0.0, 0.05)
    assert car.yaw < -0.1 and car.y < 0  # turned clockwise, i.e. to the right
    assert L.relative_angle((car.x, car.y, car.yaw), *target) < psi0  # towards the point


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


def test_psi_of_a_car_left_of_the_lane_centre_and_parallel_to_it_is_positive(straight):
    rm, lane, _, (x, y, yaw) = straight
    tx, ty, _ = rm.paths.pose1(lane, 20.0 + L.LOOKAHEAD_M)
    for lat in (0.5, -0.5):  # left of the centre line (lat > 0 is left in the paths' frame), then right
        cx, cy, cyaw = rm.paths.pose1(lane, 20.0, lat)
        assert L.lane_angle(yaw, cyaw) == pytest.approx(0.0, abs=1e-9)
        expected = math.copysign(math.atan(0.5 / L.LOOKAHEAD_M), lat)  # the point ahead lies back across
        assert L.relative_angle((cx, cy, cyaw), tx, ty) == pytest.approx(expected, abs=1e-6)
    # on the centre line, the nose turned 0.1 rad left: the point and the lane lie 0.1 rad right
    assert L.relative_angle((x, y, yaw + 0.1), tx, ty) == pytest.approx(0.1)
    assert L.lane_angle(yaw, yaw + 0.1) == pytest.approx(0.1)


def _right_turn(rm):
    from arl.sim.road import RIGHT

    for lane in np.nonzero(rm.is_connector & (rm.lane_turn == RIGHT))[0]:
        prev = np.nonzero((rm.succ == lane).any(1))[0]
        if len(prev):
            return int(prev[0]), int(lane)
    raise AssertionError("no right turn")


def _world_on(lanes, s0, lookahead_m=L.LOOKAHEAD_M):
    from arl.sim.ego import Route
    from arl.sim.world import World

    w = World("town01", "empty", lookahead_m=lookahead_m)
    w.reset(0)
    w.route = Route(w.rm, lanes, s0, 10.0)
    w.route_i, w.route_pos = 0, s0
    x, y, yaw = w.rm.paths.pose1(lanes[0], s0)
    w.car.x, w.car.y, w.car.yaw = x, y, yaw
    w._localise()
    return w


def test_world_psi_is_positive_entering_a_right_turn_and_follows_lookahead_m(rm01):
    approach, turn = _right_turn(rm01)
    s0 = rm01.paths.length[approach] - 2.0  # 2 m before the turn, aligned with the lane
    w = _world_on([approach, turn], s0)
    labels = w._labels(dict.fromkeys(("vehicle", "pedestrian", "static"), False))
    assert labels["relative_angle"] > 0.05 and labels["lane_angle"] == pytest.approx(0.0, abs=1e-6)
    tx, ty, _ = w.route.point(s0 + 5.0)
    assert labels["relative_angle"] == pytest.approx(L.relative_angle((w.car.x, w.car.y, w.car.yaw), tx, ty))
    far = _world_on([approach, turn], s0, lookahead_m=8.0)._labels(
        dict.fromkeys(("vehicle", "pedestrian", "static"), False))
    assert far["relative_angle"] > labels["relative_angle"]  # further into the turn


@pytest.mark.parametrize("bad", [0, -1.0, "far"])
def test_a_lookahead_that_is_not_positive_is_one_line_naming_the_key(bad):
    from arl.config import ConfigError
    from arl.sim.world import World

    with pytest.raises(ConfigError, match=r"^lookahead_m: .* must be > 0 metres, not"):
        World("town01", "empty", lookahead_m=bad)


def test_world_labels_hold_every_label_json_ready():
    import json

    from arl.data.format import meta_labels
    from arl.drive.episode import make_env

    env = make_env("town01", "dense")
    _, info = env.reset(seed=3)
    for _ in range(200):
        _, _, _, _, info = env.step(env.unwrapped.expert_action())
    labels = info["labels"]
    assert set(info["affordances"]) <= set(labels) and "lookahead_angle" not in labels
    kept = meta_labels(labels)
    assert set(kept) == {"lane_angle", "lane_offset", "pose", "pedestrian_distance", "vehicle_distance",
                         "light_distance", "light_state", "lane", "collision_kinds", "route_progress",
                         "route_completed", "distance_from_route"}
    assert json.loads(json.dumps(kept)) == kept
    assert set(kept["pose"]) == {"x", "y", "yaw"} and kept["light_state"] in ("red", "yellow", "green", "none")
    for key, hazard in (("pedestrian_distance", "pedestrian_hazard"), ("vehicle_distance", "vehicle_hazard")):
        assert info["affordances"][hazard] == L.hazard(labels[key])
