"""Weathers are complete and distinct; the bench and the contact sheet run."""

import numpy as np
import pytest
from PIL import Image

from arl.bench import render as bench
from arl.sim.render import sheet
from arl.sim.render.rain import N_OVERLAYS, overlays, pick
from arl.sim.scene import NEW_WEATHERS, TRAIN_WEATHERS, WEATHERS
from arl.sim.weather import get_weather


def test_six_weathers_train_and_new():
    assert TRAIN_WEATHERS == ("clear_noon", "wet_noon", "hard_rain_noon", "clear_sunset")
    assert NEW_WEATHERS == ("wet_sunset", "soft_rain_sunset")
    looks = {w: get_weather(w) for w in WEATHERS}
    assert len({(v.sun_elevation, v.visibility, v.wetness, v.rain) for v in looks.values()}) == 6
    assert looks["hard_rain_noon"].rain > looks["soft_rain_sunset"].rain > 0 == looks["wet_noon"].rain
    assert looks["clear_sunset"].sun_elevation < looks["clear_noon"].sun_elevation
    with pytest.raises(KeyError, match="known"):
        get_weather("snow")


def test_rain_overlays_are_seeded_and_picked_by_time():
    a, b = overlays(88, 200, 1.0, seed=0), overlays(88, 200, 1.0, seed=0)
    assert all(np.array_equal(x[0], y[0]) and np.array_equal(x[1], y[1]) for x, y in zip(a, b))
    assert not np.array_equal(a[0][0], overlays(88, 200, 1.0, seed=1)[0][0])
    assert len(overlays(88, 200, 0.3, seed=0)[0][0]) < len(a[0][0])
    picks = {pick(0.05 * i, 0) for i in range(N_OVERLAYS)}
    assert len(picks) == N_OVERLAYS and pick(1.0, 0) == pick(1.0, 0)


def test_render_bench_reports_ms_per_sensor():
    out = bench.run_render_bench(traffic=("regular",), frames=2, town=None)
    assert out["scene"] == "fixture"
    row = out["regular"]
    assert set(row) >= {"central", "left", "right", "bev", "all_cameras_ms", "fps_3cams"}
    assert all(row[k] > 0 for k in ("central", "left", "right", "bev"))


def test_contact_sheet_has_a_row_per_town_weather_frame(tmp_path):
    towns = [sheet.fixture_frames("town01", 2)]
    img = sheet.contact_sheet(towns, ("clear_noon", "wet_sunset"), scale=1)
    img.save(tmp_path / "sheet.png")
    loaded = Image.open(tmp_path / "sheet.png")
    assert loaded.size[1] > 4 * 88 and loaded.size[0] > 3 * 200 + 88


def test_versus_highway_env_reports_interleaved_ratios():
    pytest.importorskip("highway_env")
    row = bench.versus_highway_env(repeats=1, seconds=0.01)
    assert row["name"] == "render_vs_highway_env"
    for key in ("stock", "per_sim_step", "render_only", "compiled_over_numpy_render"):
        assert row[key]["ratio"] > 0 and row[key]["min"] <= row[key]["ratio"] <= row[key]["max"]
    assert all(v > 0 for v in row["fps"].values())


def test_the_render_only_figure_draws_every_frame(monkeypatch):
    """The step before each timed render already drew its frame: kept, the figure would
    time the kept picture (arl.sim.render.view), not the drawing."""
    from arl.sim.render.view import CameraView

    draws = []
    for name in ("_draw", "_draw_compiled"):
        real = getattr(CameraView, name)
        monkeypatch.setattr(CameraView, name, lambda self, *a, real=real: draws.append(1) or real(self, *a))
    env, step = bench.arl_env()
    run = bench._renders(env, step)
    draws.clear()
    run(3)
    assert len(draws) == 2 * 3 * len(env.sensors)  # the step's observation and the timed render
