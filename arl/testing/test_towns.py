"""Every selected town: built, driven by the expert in its presets, rendered in its own
look, and with the benchmark's 25 routes."""

import numpy as np

from arl.drive.routes import town_routes
from arl.sim.envs import TownEnv
from arl.sim.world import World, resolve_town
from arl.words import ROUTES_PER_TOWN


def _lightest(town_name, n=2):
    presets = resolve_town(town_name).presets()
    return sorted(presets, key=lambda p: (sum(presets[p]), p))[:n]


def test_town_is_driven_by_the_expert(town_name):
    for traffic in _lightest(town_name):
        w = World(town_name, traffic)
        labels = w.reset(1)
        for _ in range(200):
            labels = w.step(w.expert_action())
            assert not labels["collision"], f"{town_name} {traffic}: the expert collided"
        assert labels["route_progress"] > 0 and w.static.ground.ndim == 2 and len(w.static.light_poles) > 0


def test_town_renders_and_has_the_benchmarks_routes(town_name):
    env = TownEnv(town_name, _lightest(town_name, 1)[0], sensors=["central"])
    obs, _ = env.reset(seed=0)
    assert obs["central"].std() > 5
    assert env.town == town_name
    routes = town_routes(town_name)
    assert len(routes) == ROUTES_PER_TOWN and all(r[3] > 0 for r in routes)
    assert np.isfinite([r[3] for r in routes]).all()
