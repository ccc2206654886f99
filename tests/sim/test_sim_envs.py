"""Gym envs: the checker passes, ids are registered, and a seed fixes an episode."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import arl  # noqa: F401  (registers the arl/* ids)
from arl.registry import registry
from arl.sim.envs import TownEnv
from arl.sim.world import World


def _has_cameras() -> bool:
    try:
        import arl.plugins.sensors.cameras  # noqa: F401
    except ImportError:
        return False
    return True


needs_cameras = pytest.mark.skipif(not _has_cameras(), reason="camera sensors not available")


@pytest.fixture
def central():
    """The central camera by registry name, registered in-process until the package's
    entry points are installed, and unregistered afterwards."""
    from arl.plugins.sensors.cameras import Central

    sensors = registry("sensors")
    local = "central" not in sensors
    if local:
        sensors.register("central", Central)
    yield "central"
    if local:
        sensors.unregister("central")


def test_check_env_without_sensors():
    env = TownEnv("town01", "regular", sensors=[])
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert set(obs) == {"speed", "command"}
    assert set(info["affordances"]) == {"pedestrian_hazard", "vehicle_hazard", "red_light", "relative_angle"}
    assert set(info["infractions"]) == {"collisions", "red_lights_crossed", "lights_passed"}
    assert env.action_space.low.tolist() == [-1, 0, 0] and env.action_space.high.tolist() == [1, 1, 1]


@needs_cameras
def test_check_env_with_a_camera(central):
    env = TownEnv("town02", "regular", sensors=[central])
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert obs["central"].shape == (88, 200, 3) and obs["central"].dtype == np.uint8


def test_registered_ids():
    for town in ("Town01", "Town02"):
        env = gym.make(f"arl/{town}-v0", traffic="empty", sensors=[])
        obs, info = env.reset(seed=1)
        assert info["town"] == town.lower()
        obs, r, term, trunc, info = env.step(np.array([0.0, 0.5, 0.0], np.float32))
        assert obs["speed"][0] > 0
        env.close()


def test_episode_ends_on_collision_and_on_goal():
    env = TownEnv("town01", "empty", sensors=[], route_min_m=60.0)
    env.reset(seed=2)
    for _ in range(3000):
        _, _, term, trunc, info = env.step(env.expert_action())
        if term or trunc:
            break
    assert term and info["labels"]["route_completed"]
    env.reset(seed=2)
    for _ in range(3000):  # full throttle, wheel hard over: it leaves the road and hits something
        _, _, term, trunc, info = env.step(np.array([1.0, 1.0, 0.0], np.float32))
        if term or trunc:
            break
    assert term and (info["labels"]["collision"] or info["labels"]["distance_from_route"] > 30)


def _trajectory(seed: int, frames: int = 300):
    w = World("town01", "dense")
    w.reset(seed)
    out = []
    for k in range(frames):
        labels = w.step(w.expert_action() if k % 50 < 40 else w.random_action())
        f = w.frame_state()
        out.append((f.ego.copy(), f.vehicles.copy(), f.pedestrians.copy(), f.light_state.copy(),
                    tuple(v for k_, v in labels.items() if k_ != "collision_kinds")))
    return out


def test_same_seed_same_trajectory():
    a, b, c = _trajectory(5), _trajectory(5), _trajectory(6)
    for fa, fb in zip(a, b):
        for xa, xb in zip(fa[:4], fb[:4]):
            assert np.array_equal(xa, xb)
        assert fa[4] == fb[4]
    assert not np.array_equal(a[-1][0], c[-1][0])


@needs_cameras
def test_same_seed_same_images(central):
    def images(seed):
        env = TownEnv("town02", "regular", sensors=[central])
        env.reset(seed=seed)
        return [env.step(env.expert_action())[0]["central"] for _ in range(10)]
    for x, y in zip(images(3), images(3)):
        assert np.array_equal(x, y)


@pytest.mark.parametrize("action,message", [
    ([float("nan"), 0.5, 0.0], "action: steer=nan is not a finite number (steer, throttle, brake must be)"),
    ([0.0, float("nan"), 0.0], "action: throttle=nan is not a finite number (steer, throttle, brake must be)"),
    ([0.0, 0.5, float("inf")], "action: brake=inf is not a finite number (steer, throttle, brake must be)"),
    ([0.0, 0.5], "action [0.0, 0.5]: expected three numbers (steer, throttle, brake)"),
    ({"steer": 0.0, "throttle": 0.5}, "action {'steer': 0.0, 'throttle': 0.5}: no brake "
                                      "(expected steer, throttle, brake)"),
])
def test_non_finite_actions_are_refused_not_clipped(action, message):
    """np.clip keeps a NaN and the car read a NaN steer as full left lock: both refuse it."""
    from arl.sim.world import ActionError

    env = TownEnv("town01", "empty", sensors=[])
    env.reset(seed=0)
    pose = (env.world.car.x, env.world.car.y, env.world.t)
    with pytest.raises(ActionError) as err:
        env.step(action)
    assert str(err.value) == message
    with pytest.raises(ActionError, match="^action"):
        env.world.step(action)
    assert (env.world.car.x, env.world.car.y, env.world.t) == pose  # nothing moved
    env.step([0.0, 0.5, 0.0])  # and the env drives on
    env.step([3.0, 2.0, -1.0])  # out of range is still clipped, as before


@pytest.mark.parametrize("weather,line", [
    ("snow", "weather: unknown weather 'snow'; weathers: clear_noon, wet_noon, hard_rain_noon, clear_sunset, "
             "wet_sunset, soft_rain_sunset (or train, new, all)"),
    ([], "weather: no weather given; weathers: "),
    (["clear_noon", "fog"], "weather: unknown weather 'fog'; weathers: "),
])
def test_an_unknown_weather_fails_at_make(weather, line):
    """Issue #15, case 8: weather="snow" was accepted by make and failed at the first reset."""
    from arl.config import ConfigError

    with pytest.raises(ConfigError) as err:
        gym.make("arl/Town01-v0", weather=weather, sensors=[])
    assert str(err.value).startswith(line) and "\n" not in str(err.value)


@pytest.mark.parametrize("options,line", [
    ({"route": 999}, 'options["route"]: 999 is not (start lane, start s, goal lane)'),
    ({"route": (999, 5.0, 3)}, 'options["route"]: (999, 5.0, 3): start lane 999 is not a lane of town01 (0..175)'),
    ({"route": (3, 5.0, -1)}, 'options["route"]: (3, 5.0, -1): goal lane -1 is not a lane of town01 (0..175)'),
    ({"route": (3, 500.0, 7)}, 'options["route"]: (3, 500.0, 7): start s 500.0 is not on lane 3 (0..76.0 m)'),
    ({"route": (3, 5.0, 7.5)}, 'options["route"]: (3, 5.0, 7.5) is not (start lane, start s, goal lane)'),
    ({"weather": "snow"}, 'options["weather"]: unknown weather \'snow\'; weathers: clear_noon, wet_noon, '
                          'hard_rain_noon, clear_sunset, wet_sunset, soft_rain_sunset'),
    ({"weather": "train"}, 'options["weather"]: unknown weather \'train\'; weathers: '),
    ({"rout": (3, 5.0, 7)}, "options: unknown key 'rout'; keys: route, weather"),
])
def test_a_refused_reset_names_the_option_and_leaves_the_env_usable(options, line):
    """Issue #15, case 8: options={"route": 999} was a traceback, and a failed first reset
    left the env unusable (gymnasium's passive checker took it as done)."""
    from arl.config import ConfigError
    from arl.drive.routes import route_spec

    env = gym.make("arl/Town01-v0", traffic="empty", sensors=[])
    fresh = gym.make("arl/Town01-v0", traffic="empty", sensors=[])
    with pytest.raises(ConfigError) as err:
        env.reset(seed=3, options=options)
    assert str(err.value).startswith(line) and "\n" not in str(err.value)
    good = {"route": route_spec("town01", 2), "weather": "wet_noon"}
    (_, info), (_, info2) = env.reset(seed=3, options=good), fresh.reset(seed=3, options=good)
    assert info["weather"] == "wet_noon" and info["labels"] == info2["labels"]
    step, step2 = env.step([0.0, 0.5, 0.0]), fresh.step([0.0, 0.5, 0.0])
    assert step[4]["labels"] == step2[4]["labels"]  # as if the refused reset never happened
