"""The sensor interface the world codes against: shapes, dtypes, docs, determinism."""

import itertools

import numpy as np
import pytest

from arl.plugins.sensors.bev import BEV
from arl.plugins.sensors.cameras import Central, Left, Right
from arl.sim.render import fixtures
from arl.sim.scene import WEATHERS, FrameState

SENSORS = {"central": Central, "left": Left, "right": Right, "bev": BEV}


@pytest.mark.parametrize("name", SENSORS)
def test_shape_dtype_and_doc(name, town01, busy_frame):
    cls = SENSORS[name]
    assert cls.__doc__.strip().splitlines()[0]
    s = cls()
    s.setup(town01)
    img = s.render(busy_frame, "clear_noon")
    assert img.dtype == np.uint8 and img.shape == s.shape
    assert img.flags["C_CONTIGUOUS"]
    expected = (192, 192, 3) if name == "bev" else (88, 200, 3)
    assert s.shape == expected
    assert img.std() > 10  # not a flat colour


def test_render_before_setup_is_an_error(busy_frame):
    with pytest.raises(RuntimeError, match="setup"):
        Central().render(busy_frame, "clear_noon")


def test_unknown_weather_is_an_error(town01, busy_frame):
    cam = Central()
    cam.setup(town01)
    with pytest.raises(KeyError, match="clear_noon"):
        cam.render(busy_frame, "foggy_midnight")


@pytest.mark.parametrize("name", SENSORS)
def test_deterministic_across_instances(name, town01, busy_frame):
    a, b = SENSORS[name](), SENSORS[name]()
    a.setup(town01)
    b.setup(fixtures.demo_scene("town01"))  # an equal but distinct scene object
    for weather in ("clear_noon", "hard_rain_noon"):
        first = a.render(busy_frame, weather)
        assert np.array_equal(first, b.render(busy_frame, weather))
        assert np.array_equal(first, a.render(busy_frame, weather))


def test_cameras_differ_between_weathers(town01, busy_frame):
    cam = Central()
    cam.setup(town01)
    imgs = {w: cam.render(busy_frame, w).astype(int) for w in WEATHERS}
    for w1, w2 in itertools.combinations(WEATHERS, 2):
        assert np.abs(imgs[w1] - imgs[w2]).mean() > 3, (w1, w2)


def test_bev_ignores_weather(town01, busy_frame):
    bev = BEV()
    bev.setup(town01)
    assert np.array_equal(bev.render(busy_frame, "clear_noon"), bev.render(busy_frame, "wet_sunset"))


@pytest.mark.parametrize("name", SENSORS)
def test_town_styles_differ(name, town01, town02, busy_frame):
    a, b = SENSORS[name](), SENSORS[name]()
    a.setup(town01)
    b.setup(town02)
    diff = np.abs(a.render(busy_frame, "clear_noon").astype(int) - b.render(busy_frame, "clear_noon"))
    assert diff.mean() > 5


def test_rain_animates_with_time_only(town01, busy_frame):
    cam = Central()
    cam.setup(town01)
    later = FrameState(**{**busy_frame.__dict__, "time_s": busy_frame.time_s + 0.05})
    rain_now, rain_later = (cam.render(f, "hard_rain_noon") for f in (busy_frame, later))
    assert not np.array_equal(rain_now, rain_later)
    assert np.array_equal(cam.render(busy_frame, "clear_noon"), cam.render(later, "clear_noon"))


def test_lights_count_must_match(town01, busy_frame):
    cam = Central()
    cam.setup(town01)
    bad = FrameState(**{**busy_frame.__dict__, "light_state": busy_frame.light_state[:-1]})
    with pytest.raises(ValueError, match="light states"):
        cam.render(bad, "clear_noon")


def test_other_sizes_keep_the_field_of_view(town01, busy_frame):
    small, big = Central(), Central(width=400, height=176)
    small.setup(town01)
    big.setup(town01)
    a, b = small.render(busy_frame, "clear_noon"), big.render(busy_frame, "clear_noon")
    assert b.shape == (176, 400, 3)
    down = b.reshape(88, 2, 200, 2, 3).mean((1, 3))
    assert np.abs(down - a).mean() < 12  # the same picture, only sharper
