"""The PID controller on the real simulator, fed ground-truth affordances."""

from __future__ import annotations

import numpy as np

from arl.drive.agent import build_agent
from arl.drive.routes import route_spec, town_routes


def _turning_route(env, within_m: float = 100.0) -> int:
    """A fixed route whose first ``within_m`` metres hold a junction turn."""
    from arl.sim.ego import plan_route

    rm = env.world.rm
    for i, (lane, s0, goal, _) in enumerate(town_routes("town01")):
        route = plan_route(rm, lane, s0, np.random.default_rng(0), 0.0, goal)
        for k, ln in enumerate(route.lanes):
            if rm.is_connector[ln] and rm.lane_turn[ln] != 0 and route.offset[k] - s0 < within_m:
                return i
    raise AssertionError("no route turns early")


def test_recovers_from_a_heading_offset_on_a_straight(empty_env, gt_agent_cfg):
    env, agent = empty_env, build_agent(gt_agent_cfg)
    lane, s0, goal = route_spec("town01", 0)
    s0 = 5.0  # the start of a road lane: straight for tens of metres
    obs, info = env.reset(seed=0, options={"route": (lane, s0, goal)})
    env.world.car.yaw -= 0.3  # nose 0.3 rad to the right of the lane: the route ahead lies left
    env.world.car.v = 5.0
    obs, _, _, _, info = env.step(np.zeros(3))
    psi0 = info["affordances"]["relative_angle"]
    assert psi0 < -0.25
    agent.reset()
    worst = 0.0
    for _ in range(100):  # 5 s
        obs, _, terminated, _, info = env.step(agent.act(obs, info))
        worst = max(worst, info["labels"]["distance_from_route"])
        assert not terminated
    assert abs(info["affordances"]["relative_angle"]) < 0.03
    assert info["labels"]["distance_from_route"] < 0.3  # back on the lane centre
    assert worst < 1.75  # never left the lane


def test_tracks_a_junction_turn(empty_env, gt_agent_cfg):
    from arl.drive.episode import drive

    env, agent = empty_env, build_agent(gt_agent_cfg)
    index = _turning_route(env)
    dist = []
    outcome, info, *_ = drive(env, agent, route_spec("town01", index, 150.0), "clear_noon", 0,
                             on_frame=lambda o, i, a: dist.append(i["labels"]["distance_from_route"]))
    assert outcome == "success"
    assert max(dist) < 1.0  # inside the lane through the turn


def test_a_hazard_brakes_to_a_stop(empty_env, gt_agent_cfg):
    env, agent = empty_env, build_agent(gt_agent_cfg)
    obs, info = env.reset(seed=0, options={"route": route_spec("town01", 0)})
    agent.reset()
    for _ in range(100):
        obs, _, _, _, info = env.step(agent.act(obs, info))
    assert info["labels"]["speed"] > 4.0
    for _ in range(60):  # a walker in the way for 3 s
        info["affordances"] = {**info["affordances"], "pedestrian_hazard": 1}
        action = agent.act(obs, info)
        assert action.tolist() == [0.0, 0.0, 1.0]
        obs, _, _, _, info = env.step(action)
    assert info["labels"]["speed"] == 0.0
