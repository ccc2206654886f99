"""arl-collect's values, every one checked before anything is written (issue #15, case 7)."""

import json

import pytest

from arl.collect.run import run
from arl.collect.spec import spec_from_config
from arl.config import ConfigError

from arl.testing.compose import compose_stage


@pytest.mark.parametrize("overrides,message", [
    (["town=town99"], "town: 'town99' does not exist; towns: town01, town02"),
    (["traffic=jammed"], "traffic: town town01 has no traffic 'jammed'; its presets: empty, regular, dense"),
    (["jpeg_quality=500"], "jpeg_quality: must be a whole number in 1..100, not 500"),
    (["jpeg_quality=0"], "jpeg_quality: must be a whole number in 1..100, not 0"),
    (["jpeg_quality=high"], "jpeg_quality: must be a whole number in 1..100, not 'high'"),
    (["episodes=abc"], "episodes: must be a whole number >= 1, not 'abc'"),
    (["episodes=0"], "episodes: must be a whole number >= 1, not 0"),
    (["frames_per_episode=2.5"], "frames_per_episode: must be a whole number >= 1, not 2.5"),
    (["episodes_per_shard=-1"], "episodes_per_shard: must be a whole number >= 1, not -1"),
    (["seed=-1"], "seed: must be a whole number >= 0, not -1"),
    (["part=2", "parts=2"], "part: 2 is not in 0..1 (parts=2)"),
    (["route_min_m=far"], "route_min_m: must be a number >= 0, not 'far'"),
    (["jaywalk_rate=-0.1"], "jaywalk_rate: must be a number in 0..20.0, not -0.1"),
    (["jaywalk_rate=50"], "jaywalk_rate: must be a number in 0..20.0, not 50"),
    (["lookahead_m=abc"], "lookahead_m: must be a number, not 'abc'"),
    (["lookahead_m=0"], "lookahead_m: the look-ahead distance of psi must be > 0 metres, not 0"),
    (["policy=drunk"], "policy: 'drunk' is not one of expert, random"),
    (["expert.reaction_s=-1"], "expert.reaction_s: must be a number in 0..5, not -1"),
    (["expert.start_delay_s=later"], "expert.start_delay_s: must be a number in 0..30, not 'later'"),
    (["expert.steer_noise=2"], "expert.steer_noise: must be a number in 0..1, not 2"),
    (["expert.steer_noise_peak=-0.1"], "expert.steer_noise_peak: must be a number in 0..1, not -0.1"),
    (["+expert.blink=1"], "expert.blink: unknown key; keys: light_decel, reaction_s, start_delay_s, steer_noise, "
                          "steer_noise_peak, stop_short_m"),
    (["+episods=3"], "episods: unknown key; did you mean episodes?"),
    (["weather=snow"], "weather: unknown weather 'snow'; weathers: "),
    (["weather=[]"], "weather: no weather given"),
    (["cameras=[central,roof]"], "cameras: unknown sensor 'roof'"),
])
def test_every_bad_value_is_one_line_before_anything_is_written(tmp_path, overrides, message):
    cfg = compose_stage("collect", f"out_dir={tmp_path / 'data'}", *overrides)
    with pytest.raises(ConfigError) as err:
        spec_from_config(cfg)
    assert str(err.value).startswith(message) and "\n" not in str(err.value)
    with pytest.raises(ConfigError):
        run(cfg, tmp_path / "data")
    assert not (tmp_path / "data").exists()  # no marker to poison the folder


def test_workers_is_checked_before_anything_is_written(tmp_path):
    cfg = compose_stage("collect", f"out_dir={tmp_path / 'data'}", "workers=many")
    with pytest.raises(ConfigError, match="^workers: must be a whole number >= 1, not 'many'$"):
        run(cfg, tmp_path / "data")
    assert not (tmp_path / "data").exists()


def test_the_presets_and_the_defaults_pass(tmp_path):
    spec = spec_from_config(compose_stage("collect"))
    assert (spec.town, spec.traffic, spec.jpeg_quality) == ("town01", "regular", 90)
    for preset in ("mini_t1_50h", "paper_t1_20h_random", "paper_t2_test_1h"):
        spec_from_config(compose_stage("collect", f"dataset={preset}"))


def test_the_collection_drives_the_human_like_expert_and_records_both_actions():
    """``action`` is what moved the car, ``labels.expert_action`` the expert's own (arl.sim.ego.Expert)."""
    from arl.collect.episode import Worker, drive_episode

    spec = spec_from_config(compose_stage("collect", "cameras=[central]", "traffic=empty", "expert.steer_noise=1",
                                          "expert.start_delay_s=1"))
    assert spec.expert == {"reaction_s": 1.5, "start_delay_s": 1.0, "steer_noise": 1.0, "steer_noise_peak": 0.3,
                           "stop_short_m": 2.5, "light_decel": 6.0}
    worker = Worker()
    metas = [f["meta"] for f in drive_episode(worker, spec, 0, 0, 200)]
    assert worker.env(spec).world.expert.steer_noise == 1.0
    noised = [m for m in metas if m["action"]["steer"] != m["labels"]["expert_action"]["steer"]]
    assert noised and noised[0]["speed"] >= 0.5  # a spike starts only while it drives
    assert all(m["action"]["brake"] == m["labels"]["expert_action"]["brake"] for m in metas)
    assert metas[0]["speed"] == 0 and metas[0]["action"]["brake"] == 1  # it waits before it pulls out


def test_a_marker_without_shards_gives_way(tmp_path, monkeypatch):
    """A folder that an older arl marked with a bad value, then failed in, is not stuck."""
    import arl.collect.run as collect_run

    out = tmp_path / "data"
    out.mkdir()
    (out / ".collect.json").write_text(json.dumps({"traffic": "jammed"}))
    (out / ".shard-000000.tar.tmp").write_bytes(b"partial")  # what the failed run left
    cfg = compose_stage("collect", f"out_dir={out}", "episodes=1", "frames_per_episode=2", "cameras=[central]",
                        "workers=1", "progress=false")
    driven = []
    monkeypatch.setattr(collect_run, "collect_shards", lambda spec, todo, *a: driven.append(todo) or 0)
    monkeypatch.setattr(collect_run, "write_manifest", lambda *a, **k: {"frames": 0, "hours": 0})
    monkeypatch.setattr(collect_run, "shard_entry", lambda path: {"episodes": 0})
    run(cfg, out)
    assert driven == [[0]]
    assert json.loads((out / ".collect.json").read_text())["traffic"] == "regular"
    (out / "shard-000000.tar").write_bytes(b"")  # once a shard exists, a change is refused again
    with pytest.raises(ConfigError, match="was collected with traffic='regular', not 'dense'"):
        run(compose_stage("collect", f"out_dir={out}", "episodes=1", "frames_per_episode=2", "cameras=[central]",
                          "workers=1", "progress=false", "traffic=dense"), out)
