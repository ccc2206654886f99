"""arl-drive and the training callback as users run them, with a tiny BC model."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import torch
from PIL import Image, ImageSequence

from arl.config import ConfigError
from arl.drive.episode import OUTCOMES
from arl.plugins.agents.end_to_end import load_driving_objective
from arl.sim.scene import WEATHERS
from cli_helpers import run_cli

pytestmark = pytest.mark.cli  # every test here runs console scripts

SHORT = ["routes=1", "max_route_m=30", "max_steps=30", "traffic=empty", "workers=1", "progress=false",
         "weathers_per_route=one"]


@pytest.fixture(scope="module")
def bc_run(frames_data, tmp_path_factory) -> Path:
    """A tiny BC model, trained with the driving callback on (2 short routes every 5 steps)."""
    out = tmp_path_factory.mktemp("bc") / "run"
    run_cli("arl-train", "objective=bc", "encoder=tiny", "debug=default", f"data.train={frames_data}",
            f"out_dir={out}", "callbacks=driving", "callbacks.driving.every_n_steps=5",
            "callbacks.driving.routes=2", "callbacks.driving.max_route_m=30", "callbacks.driving.max_steps=20",
            "callbacks.driving.traffic=empty")
    return out


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_the_callback_logs_driving_metrics(bc_run):
    rows = [r for path in sorted((bc_run / "logs").glob("version_*/metrics.csv")) for r in csv.DictReader(open(path))]
    drive = [r for r in rows if r.get("drive/success_rate")]
    assert [int(r["step"]) for r in drive] == [5, 10]
    for r in drive:
        assert 0 <= float(r["drive/success_rate"]) <= 100 and float(r["drive/route_completion"]) >= 0
        assert "drive/collisions_vehicle" in r and "drive/red_light_rate" in r


def test_end_to_end_agent_drives_from_a_checkpoint_with_video(bc_run, tmp_path):
    out = tmp_path / "drive"
    run_cli("arl-drive", "agent=end_to_end", f"model_ckpt={bc_run}", "video=true", f"out_dir={out}", *SHORT)
    res = json.loads((out / "results.json").read_text())
    assert res["episodes"] == 1 and res["agent"]["name"] == "end_to_end"
    (row,) = list(csv.DictReader(open(out / "episodes.csv")))
    assert row["outcome"] in OUTCOMES
    (gif,) = (out / "videos").glob("*.gif")
    with Image.open(gif) as im:
        assert im.width == 200 + 176  # camera beside the bev
        # every step is shown (a car standing still films one picture, which the GIF keeps once, for longer)
        shown_ms = sum(frame.info["duration"] for frame in ImageSequence.Iterator(im))
        assert abs(shown_ms - 1000 * float(row["time_s"])) <= 100


def test_wrong_checkpoint_kinds_are_named(bc_run, tmp_path):
    probe = tmp_path / "probe"
    probe.mkdir()
    (probe / "affordance_model.yaml").write_text("encoder: {name: tiny}\n")
    proc = run_cli("arl-drive", "agent=end_to_end", f"model_ckpt={probe}", f"out_dir={tmp_path / 'a'}", *SHORT,
                   check=False)
    assert proc.returncode == 2 and "is an arl-probe run" in proc.stderr and "Traceback" not in proc.stderr

    ckpt = torch.load(bc_run / "checkpoints" / "last.ckpt", weights_only=True)
    ckpt["arl_config"]["objective"] = {"name": "inverse"}
    (tmp_path / "inv" / "checkpoints").mkdir(parents=True)
    torch.save(ckpt, tmp_path / "inv" / "checkpoints" / "last.ckpt")
    with pytest.raises(ConfigError, match="objective=inverse checkpoint, which predicts no actions; "
                                          "expected objective=bc"):
        load_driving_objective(tmp_path / "inv")
    with pytest.raises(ConfigError, match="last.ckpt does not exist"):
        load_driving_objective(tmp_path)


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_unknown_town_route_and_key_are_named(tmp_path):
    proc = run_cli("arl-drive", "town=town7", "route=3", f"out_dir={tmp_path / 'a'}", check=False)
    assert proc.returncode == 2 and "town: 'town7' does not exist; towns: town01, town02" in proc.stderr
    proc = run_cli("arl-drive", "route=25", f"out_dir={tmp_path / 'b'}", check=False)
    assert proc.returncode == 2 and "route: town01 has routes 0..24, not 25" in proc.stderr
    proc = run_cli("arl-drive", "+agent.lateral.kq=1", f"out_dir={tmp_path / 'c'}", check=False)
    assert proc.returncode == 2 and "agent.lateral.kq: unknown key" in proc.stderr
    proc = run_cli("arl-drive", "+speed=3", f"out_dir={tmp_path / 'd'}", check=False)
    assert proc.returncode == 2 and "speed: unknown key" in proc.stderr
    proc = run_cli("arl-drive", "lookahead_m=-1", f"out_dir={tmp_path / 'e'}", check=False)
    assert proc.returncode == 2 and proc.stderr.strip().splitlines()[-1] == (
        "error: lookahead_m: the look-ahead distance of psi must be > 0 metres, not -1")


@pytest.mark.parametrize("override,line", [
    ("routes=abc", "routes: must be a whole number, not 'abc'"),
    ("blocked_s=0", "blocked_s: must be a number > 0 or null, not 0"),
    ("weather=snow", "weather: unknown weather 'snow'; weathers: clear_noon, wet_noon, hard_rain_noon, "
                     "clear_sunset, wet_sunset, soft_rain_sunset (or train, new, all)"),
])
def test_bad_values_are_one_line_and_write_nothing(tmp_path, override, line):
    """Issue #15, case 8: routes=abc was a traceback, weather=snow found after config.yaml
    was written (tests/test_schema.py has the others, in-process)."""
    proc = run_cli("arl-drive", override, f"out_dir={tmp_path / 'run'}", check=False)
    assert proc.returncode == 2 and proc.stderr.strip() == f"error: {line}"
    assert not (tmp_path / "run").exists()


def test_arl_drive_weather_all(tmp_path):
    out = tmp_path / "all"
    run_cli("arl-drive", "weather=all", "traffic=empty", "routes=2", "max_route_m=20", "max_steps=40", "workers=1",
            "progress=false", f"out_dir={out}")
    results = json.loads((out / "results.json").read_text())
    assert results["episodes"] == 12 and results["weather"] == "all" and results["weathers"] == list(WEATHERS)
