"""The expert autopilot drives short routes cleanly; the random policy does not."""

import numpy as np
import pytest

from arl.sim.world import World

MAX_FRAMES = 4000  # 200 s: a 100-150 m route with up to two red lights


@pytest.mark.parametrize("traffic,seeds", [("empty", (0, 1)), ("regular", (0, 1, 2)), ("dense", (0, 1, 2))])
def test_expert_finishes_routes_without_collision(traffic, seeds):
    w = World("town01", traffic, route_min_m=100.0)
    for seed in seeds:
        labels = w.reset(seed)
        red_waits = []
        for _ in range(MAX_FRAMES):
            labels = w.step(w.expert_action())
            assert not labels["collision"], (seed, labels["collision_kinds"], labels["time_s"])
            if w.labels["speed"] < 0.1 and w.ego_lane >= 0 and w.lane_light[w.ego_lane] >= 0 \
                    and w.lights.state[w.lane_light[w.ego_lane]] == 2 \
                    and w.rm.stop_s(w.ego_lane) - w.ego_s < 6.0:
                red_waits.append(labels["red_light"])
            if labels["route_completed"]:
                break
        assert labels["route_completed"], (seed, labels["route_progress"])
        inf = w.infractions
        assert inf["red_lights_crossed"] == 0 and sum(inf["collisions"].values()) == 0
        assert labels["distance_from_route"] < 1.0
        assert all(red_waits)  # waiting at its stop line on red, the red_light label is on


def test_expert_commands_match_the_route():
    w = World("town02", "empty", route_min_m=150.0)
    w.reset(3)
    seen = set()
    for _ in range(MAX_FRAMES):
        labels = w.step(w.expert_action())
        seen.add(labels["command"])
        lane = w.ego_lane
        if w.rm.is_connector[lane] and w.rm.node_signalised[w.rm.lane_node[lane]]:
            assert labels["command"] == ("straight", "left", "right")[w.rm.lane_turn[lane]]
        if labels["route_completed"]:
            break
    assert "follow" in seen and len(seen) >= 2


def test_random_policy_leaves_the_lane():
    w = World("town01", "regular", route_min_m=100.0)
    left_route = crashed = 0
    for seed in range(3):
        w.reset(seed)
        for _ in range(1200):
            labels = w.step(w.random_action())
            if labels["collision"]:
                crashed += 1
                break
            if labels["lane"] < 0:
                left_route += 1
    assert left_route > 0 and crashed > 0
    steer = np.array([w.random_action()[0] for _ in range(200)])
    assert 0.5 < np.corrcoef(steer[:-1], steer[1:])[0, 1]  # temporally correlated
