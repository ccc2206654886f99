"""Objects land where geometry says, in the right camera, with correct occlusion."""

import numpy as np
import pytest

from arl.plugins.sensors.bev import BEV
from arl.plugins.sensors.cameras import Central, Left, Right
from arl.sim.render import fixtures
from arl.sim.render.topdown import LIGHT_RGB, VEHICLE_RGB
from arl.sim.scene import GREEN, RED, VAN, FrameState

BLUE, RED_CAR = (0, 0, 255), (255, 0, 0)
CAR = (4.5, 1.9, 1.5)


def colour_mask(img, rgb, tol):
    return np.all(np.abs(img.astype(int) - np.asarray(rgb)) <= tol, axis=-1)


def blueish(img):
    px = img.astype(int)
    return (px[..., 2] > 150) & (px[..., 0] < 60) & (px[..., 1] < 60)  # not the sky


def reddish(img):
    px = img.astype(int)
    return (px[..., 0] > 170) & (px[..., 1] < 90) & (px[..., 2] < 90)


def render(cls, scene, frame, weather="clear_noon"):
    cam = cls()
    cam.setup(scene)
    return cam.render(frame, weather)


def pixel(cls, point):
    row, col = cls().view.rig.project(np.array([point]))[0]
    return int(round(row)), int(round(col))


def test_vehicle_in_front_of_a_building_covers_it():
    scene = fixtures.open_scene(buildings=[(32.0, 0.0, 2.0, 10.0, 0.0, 12.0)])
    empty = FrameState.empty()
    r, c = pixel(Central, (12.0, 0.0, 0.75))
    assert not blueish(render(Central, scene, empty))[r, c]  # the building is there
    car = fixtures.with_vehicles(FrameState.empty(), [(14.25, 0.0, 0.0, *CAR)], [BLUE])
    img = render(Central, scene, car)
    assert blueish(img)[r, c]
    above = pixel(Central, (30.0, 0.0, 6.0))
    assert not blueish(img)[above]  # the building still shows above the car


def test_nearer_vehicle_covers_a_farther_one_whatever_their_order():
    scene = fixtures.open_scene()
    rows = [(12.25, 0.0, 0.0, *CAR), (22.6, 0.0, 0.0, 5.2, 2.1, 3.0)]
    near_px = pixel(Central, (10.0, 0.0, 0.75))
    far_px = pixel(Central, (20.0, 0.0, 2.6))  # above the near car's roof
    for order in ([0, 1], [1, 0]):
        f = fixtures.with_vehicles(FrameState.empty(), np.array(rows)[order],
                                   np.array([BLUE, RED_CAR])[order], np.array([0, VAN])[order])
        img = render(Central, scene, f)
        assert blueish(img)[near_px] and not reddish(img)[near_px]
        assert reddish(img)[far_px]
        if order == [0, 1]:
            first = img
    assert np.array_equal(first, img)


def test_vehicle_straight_ahead_is_central_not_left_centre():
    scene = fixtures.open_scene()
    f = fixtures.with_vehicles(FrameState.empty(), [(17.0, 0.0, 0.0, *CAR)], [BLUE])
    central, left = render(Central, scene, f), render(Left, scene, f)
    assert blueish(central)[:, 95:105].sum() > 20
    assert blueish(left)[:, 80:120].sum() == 0
    cols = np.nonzero(blueish(left).any(0))[0]
    assert cols.size and cols.min() > 120  # 30 deg to the right of the left camera's axis


def test_vehicle_45_degrees_right_is_in_the_right_camera():
    scene = fixtures.open_scene()
    f = fixtures.with_vehicles(FrameState.empty(), [(2.0 + 12.0, -12.0, 0.0, *CAR)], [BLUE])
    right, central = render(Right, scene, f), render(Central, scene, f)
    cols = np.nonzero(blueish(right).any(0))[0]
    assert cols.size and 100 < np.median(cols) < 150  # 15 deg right of its axis
    assert blueish(central)[:, 80:120].sum() == 0


@pytest.mark.parametrize("weather", ["clear_noon", "hard_rain_noon", "wet_sunset"])
def test_red_light_shows_red_towards_its_traffic(weather):
    light = (14.0, -5.0, np.pi, 3.2)  # faces the ego, which drives east
    scene = fixtures.open_scene(lights=[light])
    r, c = pixel(Central, (light[0] - 0.3, light[1], light[3] + 0.3))  # the red (top) lamp
    win = (slice(r - 2, r + 3), slice(c - 2, c + 3))
    f = FrameState.empty(n_lights=1)
    f.light_state[:] = RED
    assert reddish(render(Central, scene, f, weather))[win].any()
    f.light_state[:] = GREEN
    img = render(Central, scene, f, weather)
    assert not reddish(img).any()
    px = img.astype(int)
    assert ((px[..., 1] > 150) & (px[..., 0] < 120)).any()  # the green lamp instead
    away = fixtures.open_scene(lights=[(14.0, -5.0, 0.0, 3.2)])  # facing away: housing only
    f.light_state[:] = RED
    assert not reddish(render(Central, away, f, weather)).any()


def test_bev_is_ego_centred_and_rotated():
    scene = fixtures.open_scene()
    for yaw in (0.0, np.pi / 2, 2.5):
        fwd, left = np.array([np.cos(yaw), np.sin(yaw)]), np.array([-np.sin(yaw), np.cos(yaw)])
        ego = (5.0, -2.0, yaw, 0.0, 4.5)
        ahead = np.array(ego[:2]) + 10 * fwd
        to_left = np.array(ego[:2]) + 10 * left
        f = fixtures.with_vehicles(FrameState.empty(ego=ego),
                                   [(*ahead, yaw, *CAR), (*to_left, yaw, *CAR)], [BLUE, BLUE])
        bev = BEV()
        bev.setup(scene)
        rows, cols = np.nonzero(colour_mask(bev.render(f), VEHICLE_RGB, 0))
        up = rows < 96 - 20  # 10 m / 0.25 m = 40 px above the centre
        assert up.any() and np.all(np.abs(cols[up] - 96) < 6)
        side = cols < 96 - 20
        assert side.any() and np.all(np.abs(rows[side] - 96) <= 10)  # 4.5 m long: 18 px
        assert up.sum() + side.sum() == rows.size


def test_bev_draws_light_state_colours():
    scene = fixtures.open_scene(lights=[(8.0, -5.0, np.pi, 3.2)])
    f = FrameState.empty(n_lights=1)
    f.light_state[:] = RED
    bev = BEV()
    bev.setup(scene)
    assert colour_mask(bev.render(f), LIGHT_RGB[RED], 0).sum() > 4
    f.light_state[:] = GREEN
    assert colour_mask(bev.render(f), LIGHT_RGB[RED], 0).sum() == 0
