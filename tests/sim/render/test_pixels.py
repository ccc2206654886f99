"""The renderer's pixels do not change with its speed-ups (datasets and results depend on them).

Two checks: (1) frames of the fixture towns, every weather, the three cameras and the
bev, hash to what the renderer drew before its compiled kernels (the checksums were
taken from that code), on the numpy path and on the compiled one; (2) the compiled
kernels (arl.sim.render.kernels, with numba) give byte-identical frames to the numpy
path on an expert-driven episode in a real town, dense traffic, every weather.
"""

import hashlib
from dataclasses import replace

import numpy as np
import pytest

from arl.sim.render import fixtures, kernels
from arl.sim.render.boxes import Boxes
from arl.sim.render.surfaces import box_slots
from arl.sim.scene import WEATHERS
from arl.sim.sensor import build_sensor

SENSORS = ("central", "left", "right", "bev")
# sha256 (first 32 hex digits) of the frames of _fixture_frames per (style, weather),
# rendered by the renderer before the compiled kernels existed
BEFORE = {
    "town01/clear_noon": "e403ff0dd3a1d3ae8c7ce229cfb29898",
    "town01/wet_noon": "0a4fee10ac97a3dc2f52f8e2707c0481",
    "town01/hard_rain_noon": "cf02a6f95cfdae53ddc90c9e833aef79",
    "town01/clear_sunset": "1f0e176e79798a9ffb02cd72f95bed42",
    "town01/wet_sunset": "6900df90009c9de8fb2504846347ca6b",
    "town01/soft_rain_sunset": "6082a99da5b41f82a79714c7fbe94016",
    "town02/clear_noon": "e1ed2eb1651558135e282b81dd7c2429",
    "town02/wet_noon": "2c4d6e192ce8d5a5f0920e2c7524477f",
    "town02/hard_rain_noon": "662d2d46cfa955772deb0c1aab4847f4",
    "town02/clear_sunset": "1e4a7329c4a2afcd954458b79f0497bf",
    "town02/wet_sunset": "8295464e6ae63671f44b0ca4c159eb5e",
    "town02/soft_rain_sunset": "3798a81d0b76870dae064b74062720d5",
}


def _fixture_frames(style):
    static = fixtures.demo_scene(style)
    base = fixtures.traffic(static, 20, 125, seed=3)
    return static, [replace(base, ego=np.array([-60.0 + 7 * i, -fixtures.HALF / 2, 0.1 * i, 5, 4.5], np.float32),
                            time_s=0.13 * i) for i in range(6)]


@pytest.fixture(params=[False, True], ids=["numpy", "compiled"])
def path(request, monkeypatch):
    if request.param and not kernels.ready():
        pytest.skip("numba is not installed: no compiled kernels")
    monkeypatch.setattr(kernels, "AVAILABLE", request.param)
    return request.param


@pytest.mark.parametrize("style", ["town01", "town02"])
def test_pixels_as_before(style, path):
    static, frames = _fixture_frames(style)
    sensors = {n: build_sensor(n)[0] for n in SENSORS}
    for s in sensors.values():
        s.setup(static)
    for wi, weather in enumerate(WEATHERS):
        h = hashlib.sha256()
        for i, frame in enumerate(frames):
            if (i + wi) % 2:
                continue
            for s in sensors.values():
                h.update(s.render(frame, weather).tobytes())
        assert h.hexdigest()[:32] == BEFORE[f"{style}/{weather}"], (style, weather)


@pytest.mark.skipif(not kernels.ready(), reason="numba is not installed: no compiled kernels")
@pytest.mark.parametrize("town,seed", [("town01", 0), ("town02", 5)])
def test_compiled_kernels_draw_the_numpy_pixels(town, seed, monkeypatch):
    from arl.sim.world import World

    world = World(town, "dense")
    world.reset(seed)
    frames = []
    for _ in range(8):
        for _ in range(5):
            world.step(world.expert_action())
        frames.append(world.frame_state())
    cams = [build_sensor(n)[0] for n in ("central", "left", "right")]
    for cam in cams:
        cam.setup(world.static)
    for i, frame in enumerate(frames):
        for weather in WEATHERS[i % 2::2]:
            for cam in cams:
                monkeypatch.setattr(kernels, "AVAILABLE", False)
                want = cam.render(frame, weather)
                monkeypatch.setattr(kernels, "AVAILABLE", True)
                got = cam.render(frame, weather)
                assert got.dtype == want.dtype and got.shape == want.shape and got.flags["C_CONTIGUOUS"]
                assert np.array_equal(got, want), (town, i, weather, cam.yaw_deg)
        # the cameras of a frame share its boxes and their slot colours: compare those apart
        town_ = cams[0].view.town
        ego_boxes = []
        for compiled in (False, True):
            monkeypatch.setattr(kernels, "AVAILABLE", compiled)
            town_._last = None
            ego_boxes.append(cams[0].view.boxes(frame).m)
        assert np.array_equal(*ego_boxes)
        boxes, palette = cams[0].view.boxes(frame), town_.palette
        slots = []
        for compiled in (False, True):
            monkeypatch.setattr(kernels, "AVAILABLE", compiled)
            slots.append(box_slots(Boxes(boxes.m.copy()), palette))
        assert all(np.array_equal(a, b) for a, b in zip(*slots))


def test_a_numba_that_does_not_import_leaves_the_numpy_path(monkeypatch):
    import sys

    monkeypatch.setattr(kernels, "AVAILABLE", True)
    monkeypatch.setattr(kernels, "_imported", False)
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba raises ImportError
    with pytest.warns(UserWarning, match="numba does not import"):
        assert kernels.ready() is False
    static, frames = _fixture_frames("town01")
    cam = build_sensor("central")[0]
    cam.setup(static)
    assert cam.render(frames[0], "clear_noon").shape == (88, 200, 3)



@pytest.mark.parametrize("weather", ["clear_noon", "hard_rain_noon"])
def test_a_standing_camera_keeps_its_picture_to_the_byte(weather, path, monkeypatch):
    """The ego stands while a car drives off beyond the camera's range and the lights
    change: the kept picture (arl.sim.render.view) is what a camera drawing every frame
    afresh gives, rain streaks included, and it is drawn again only when something in
    range changed (the car in range, leaving, the lights)."""
    static, frames = _fixture_frames("town01")
    base = frames[0]  # the ego at x = -60
    standing = []
    for i, x in enumerate((-40.0, -40.0, 100.0, 150.0, 150.0, 150.0)):
        car = np.array([[x, -fixtures.HALF / 2, 0.0, 4.5, 1.8, 1.5]], np.float32)
        standing.append(replace(base, vehicles=np.concatenate([base.vehicles, car]),
                                vehicle_kind=np.append(base.vehicle_kind, 0).astype(np.int32),
                                vehicle_color=np.concatenate([base.vehicle_color, [[200, 0, 0]]]).astype(np.uint8),
                                light_state=((base.light_state + (i == 5)) % 3).astype(np.int8), time_s=0.05 * i))
    kept = build_sensor("central")[0]
    kept.setup(static)
    draw = "_draw_compiled" if path else "_draw"
    real, draws = getattr(kept.view, draw), []
    monkeypatch.setattr(kept.view, draw, lambda *a: draws.append(1) or real(*a))
    for frame in standing:
        fresh = build_sensor("central")[0]
        fresh.setup(static)
        assert np.array_equal(kept.render(frame, weather), fresh.render(frame, weather))
    assert len(draws) == 3  # the first frame, the car gone from range (100 and 150 m out: the same), the lights
