"""Episode accounting on constructed scenes: red light, pedestrian hit, timeout, off route, blocked."""

from __future__ import annotations

import numpy as np
import pytest

from arl.drive.agent import build_agent
from arl.drive.episode import ClearWait, make_env, run_episode
from arl.drive.routes import route_spec
from arl.sim.scene import RED


class Scripted:
    """A fixed action, or the GT agent with some affordances masked."""

    sensors: list = []

    def __init__(self, action=None, inner=None, ignore=()):
        self.action, self.inner, self.ignore = action, inner, ignore

    def reset(self):
        if self.inner:
            self.inner.reset()

    def act(self, obs, info):
        if self.action is not None:
            return np.asarray(self.action, np.float32)
        info = {**info, "affordances": {**info["affordances"], **dict.fromkeys(self.ignore, 0)}}
        return self.inner.act(obs, info)


def _episode(env, agent, route, **kw):
    return run_episode(env, agent, "town01", env.traffic, 0, route, "clear_noon", 0, 0, **kw)


@pytest.fixture
def all_red_env(empty_env):
    """The empty town with every light red, always (as the world and the labels read it)."""
    lights = empty_env.world.lights
    real_update = lights.update

    def update(t):
        lights.state = np.full_like(real_update(t), RED)
        return lights.state

    lights.update = update
    yield empty_env
    del lights.update


def test_red_lights_run_are_counted_not_fatal(all_red_env, gt_agent_cfg):
    blind = Scripted(inner=build_agent(gt_agent_cfg), ignore=("red_light",))
    ep = _episode(all_red_env, blind, route_spec("town01", 0, 250.0))
    assert ep.outcome == "success"
    assert ep.lights_passed >= 1 and ep.red_lights_crossed == ep.lights_passed


def test_the_tuned_agent_stops_for_all_red(all_red_env, gt_agent_cfg):
    env, agent = all_red_env, build_agent(gt_agent_cfg)
    obs, info = env.reset(seed=0, options={"route": route_spec("town01", 0, 250.0)})
    for _ in range(1200):
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        assert not (terminated or truncated)
    assert info["infractions"]["red_lights_crossed"] == 0
    assert info["labels"]["speed"] == 0.0 and info["affordances"]["red_light"] == 1


def test_a_pedestrian_hit_ends_the_episode():
    env = make_env("town01", "regular")
    w = env.world

    class IntoTheWalker(Scripted):
        def act(self, obs, info):
            w.car.x, w.car.y = float(w.peds.x[0]), float(w.peds.y[0])  # the ego where walker 0 stands
            return np.zeros(3, np.float32)

    ep = _episode(env, IntoTheWalker(), route_spec("town01", 0))
    assert ep.outcome == "collision_pedestrian" and ep.collisions_pedestrian == 1 and ep.steps == 1


def test_standing_still_times_out(empty_env):
    route = route_spec("town01", 0, 40.0)
    ep = _episode(empty_env, Scripted(action=[0, 0, 1]), route)
    assert ep.outcome == "timeout"
    assert abs(ep.time_s - 0.8 * ep.route_length_m) < 0.1 and ep.completion == 0.0


def _labels(speed=0.0, vehicle=None, walker=None, light="none"):
    return {"speed": speed, "vehicle_distance": vehicle, "pedestrian_distance": walker, "light_state": light}


def test_the_clear_wait_counts_standing_with_nothing_ahead_until_the_car_moves():
    wait = ClearWait()
    assert wait.step(_labels(), 1.0) == 1.0
    assert wait.step(_labels(vehicle=15.0), 1.0) == 1.0  # a reason to stand holds the clock...
    assert wait.step(_labels(light="red"), 1.0) == wait.step(_labels(light="yellow"), 1.0) == 1.0
    assert wait.step(_labels(walker=19.0), 1.0) == 1.0
    assert wait.step(_labels(light="green"), 1.0) == 2.0  # ...and does not reset it: light cycles add up
    assert wait.step(_labels(speed=0.4), 1.0) == 3.0  # still standing (below STANDING_MPS)
    assert wait.step(_labels(speed=0.5), 1.0) == 0.0 and wait.longest == 3.0  # moving resets it
    assert wait.step(_labels(), 0.5) == 0.5 and wait.longest == 3.0


def test_standing_with_the_way_clear_is_blocked_after_blocked_s(empty_env):
    route = route_spec("town01", 0, 40.0)
    timeout = _episode(empty_env, Scripted(action=[0, 0, 1]), route)
    assert timeout.outcome == "timeout" and abs(timeout.stood_clear_s - timeout.time_s) < 0.1
    ep = _episode(empty_env, Scripted(action=[0, 0, 1]), route, blocked_s=2.0)
    assert ep.outcome == "blocked" and ep.steps == 40 and ep.stood_clear_s == 2.0 and ep.completion == 0.0


def test_standing_at_a_red_light_is_never_blocked(all_red_env, gt_agent_cfg):
    ep = _episode(all_red_env, build_agent(gt_agent_cfg), route_spec("town01", 0, 250.0), blocked_s=1.0)
    assert ep.outcome == "timeout" and ep.red_lights_crossed == 0 and ep.stood_clear_s < 1.0


def test_the_ground_truth_driver_in_traffic_is_not_blocked(gt_agent_cfg):
    env, agent, route = make_env("town01", "regular"), build_agent(gt_agent_cfg), route_spec("town01", 3, 150.0)
    free, held = _episode(env, agent, route), _episode(env, agent, route, blocked_s=1.0)
    assert free.outcome == held.outcome == "success" and free.steps == held.steps
    assert free.stood_clear_s < 1.0


def test_leaving_the_route_by_30_m_ends_it(empty_env):
    env = empty_env
    route = route_spec("town01", 0)
    env.reset(seed=0, options={"route": route})
    w = env.world
    far = [int(lane) for lane in np.nonzero(~w.rm.is_connector)[0] if int(lane) not in w.route.index_of]
    x, y, yaw = next(p for p in (w.rm.paths.pose1(lane, 10.0) for lane in far) if _far_from(w, p, 40.0))

    class Teleport(Scripted):
        def act(self, obs, info):
            w.car.x, w.car.y, w.car.yaw = x, y, yaw
            return np.zeros(3, np.float32)

    ep = _episode(env, Teleport(), route)
    assert ep.outcome == "off_route" and ep.steps == 1


def _far_from(w, pose, metres: float) -> bool:
    x, y, _ = pose
    lanes = np.repeat(w.route.lanes, 20)
    xs, ys = w.rm.paths.xy(lanes, np.tile(np.linspace(0, 1, 20), len(w.route.lanes)) * w.rm.paths.length[lanes])
    return float(np.min(np.hypot(xs - x, ys - y))) > metres
