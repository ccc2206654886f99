"""The benchmark's routes, seeds and files, and the ground-truth agent in dense traffic."""

from __future__ import annotations

import csv
import json

import pytest
from omegaconf import OmegaConf

from arl.config import ConfigError, conf_dir
from arl.drive.benchmark import Condition, run_conditions
from arl.drive.routes import ROUTES_PER_TOWN, select_routes, town_routes
from arl.sim.scene import TRAIN_WEATHERS


def test_routes_are_fixed_and_long():
    first = {town: town_routes(town) for town in ("town01", "town02")}
    town_routes.cache_clear()
    for town, at_least in (("town01", 680.0), ("town02", 465.0)):
        routes = town_routes(town)
        assert routes == first[town]  # drawn again, the same
        assert len(routes) == ROUTES_PER_TOWN and len(set(routes)) == ROUTES_PER_TOWN
        assert min(r[3] for r in routes) >= at_least


def test_ground_truth_agent_succeeds_in_dense_traffic(gt_agent_cfg):
    condition = Condition(agent=gt_agent_cfg, town="town01", traffic="dense", routes=[0, 1, 2], max_route_m=150.0)
    (episodes,) = run_conditions([condition])
    assert [e.outcome for e in episodes] == ["success"] * 12
    assert all(e.red_lights_crossed == 0 for e in episodes)
    # NoCrash: every route under every weather of the set, in the set's order
    assert [(e.route, e.weather) for e in episodes] == [(r, w) for r in range(3) for w in TRAIN_WEATHERS]


def test_one_weather_per_route_cycles_the_set(gt_agent_cfg):
    condition = Condition(agent=gt_agent_cfg, town="town01", traffic="empty", routes=[0, 1, 2], repetitions=2,
                          weathers_per_route="one")
    assert [(r, k, w) for r, k, w, _ in condition.episodes()] == [
        (0, 0, "clear_noon"), (1, 0, "wet_noon"), (2, 0, "hard_rain_noon"),
        (0, 1, "wet_noon"), (1, 1, "hard_rain_noon"), (2, 1, "clear_sunset")]
    assert len(Condition(agent=gt_agent_cfg, weather="new", routes=[0, 1, 2]).episodes()) == 6
    with pytest.raises(ConfigError, match="weathers_per_route: 'some' is not one of all, one"):
        run_conditions([Condition(agent=gt_agent_cfg, weathers_per_route="some")])
    with pytest.raises(ConfigError, match="lookahead_m: .* must be > 0 metres, not -2"):
        run_conditions([Condition(agent=gt_agent_cfg, lookahead_m=-2)])


def test_results_do_not_depend_on_workers(gt_agent_cfg):
    condition = Condition(agent=gt_agent_cfg, town="town02", traffic="regular", routes=[3, 4], repetitions=2,
                          max_route_m=80.0)
    one = [(e.outcome, e.steps, e.seed) for e in run_conditions([condition], workers=1)[0]]
    two = [(e.outcome, e.steps, e.seed) for e in run_conditions([condition], workers=2)[0]]
    assert one == two
    assert len({s for _, _, s in one}) == 4  # every (route, repetition) has its own seed


@pytest.mark.parametrize("workers", [1, 2])
def test_a_camera_less_agent_drives_each_episode_once_for_both_weather_sets(gt_agent_cfg, workers):
    conditions = [Condition(agent=gt_agent_cfg, town="town02", traffic="regular", weather=w, routes=[3, 4],
                            max_route_m=60.0) for w in ("train", "new")]
    train, new = run_conditions(conditions, workers=workers)
    assert [e.weather for e in new] == ["wet_sunset", "soft_rain_sunset"] * 2  # the new set's own weathers...
    drive = {e.route: (e.outcome, e.steps) for e in train if e.cpu_s > 0}
    assert sorted(drive) == [3, 4]  # ...each route driven once, the other five weathers copies of it
    assert all((e.outcome, e.steps) == drive[e.route] for e in train + new)
    assert sum(e.cpu_s == 0 for e in train + new) == 10


def test_bad_routes_and_towns_are_named():
    with pytest.raises(ConfigError, match=r"routes 0\.\.24, not 25"):
        select_routes("town01", route=25)
    with pytest.raises(ConfigError, match="routes: must be 1..25"):
        select_routes("town01", routes=40)
    with pytest.raises(ConfigError, match="town: 'town9' does not exist; towns: town01, town02"):
        run_conditions([Condition(agent={"name": "affordances"}, town="town9")])


def test_results_files(tmp_path, gt_agent_cfg):
    from arl.drive.run import run

    cfg = OmegaConf.load(f"{conf_dir()}/drive.yaml")
    cfg.pop("defaults")
    cfg.agent = gt_agent_cfg
    cfg.merge_with({"traffic": "empty", "routes": 2, "repetitions": 2, "workers": 1, "progress": False,
                    "out_dir": str(tmp_path), "max_route_m": 60, "weathers_per_route": "one"})
    (res,) = run(cfg, tmp_path)
    saved = json.loads((tmp_path / "results.json").read_text())
    assert saved == json.loads(json.dumps(res))
    assert saved["episodes"] == 4 and saved["success_rate"] == 100.0
    assert saved["per_repetition"]["success_rate"] == [100.0, 100.0]
    assert all(95 < c <= 100 for c in saved["per_repetition"]["route_completion"])  # the goal: 2 m before the end
    assert saved["collisions"] == {"vehicle": 0, "pedestrian": 0, "static": 0} and saved["timeouts"] == 0
    assert {"town", "traffic", "weather", "agent", "red_light_rate", "route_completion"} <= set(saved)
    rows = list(csv.DictReader(open(tmp_path / "episodes.csv")))
    assert [(r["route"], r["repetition"], r["outcome"]) for r in rows] == \
        [("0", "0", "success"), ("1", "0", "success"), ("0", "1", "success"), ("1", "1", "success")]
    assert {"weather", "seed", "red_lights_crossed", "lights_passed", "route_length_m", "completion",
            "time_s"} <= set(rows[0])


def test_ground_truth_video_renders_cameras_only_for_the_video(tmp_path, gt_agent_cfg):
    from arl.drive.benchmark import WorkerState

    condition = Condition(agent=gt_agent_cfg, town="town01", traffic="empty", routes=[0], max_route_m=20.0,
                          max_steps=40, video_dir=str(tmp_path))
    env, agent = WorkerState().env_and_agent(condition)
    assert agent.sensors == [] and env.sensor_names == ["central", "bev"]
    (episodes,) = run_conditions([condition])
    (gif,) = tmp_path.glob("town01_empty_clear_noon_r00_k0_*.gif")
    assert gif.stat().st_size > 1000 and episodes[0].steps == 40


def test_the_all_weather_set_drives(gt_agent_cfg):
    """weather=all is every weather, train and new, as arl-collect takes it."""
    from arl.sim.scene import WEATHERS

    condition = Condition(agent=gt_agent_cfg, town="town01", traffic="empty", weather="all", routes=[0, 1],
                          max_route_m=20.0, max_steps=40)
    assert condition.weathers() == WEATHERS
    (episodes,) = run_conditions([condition])
    assert len(episodes) >= 2 and {e.weather for e in episodes} <= set(WEATHERS)
