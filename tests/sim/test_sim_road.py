"""Town geometry: the vectorised mirror agrees with highway-env, towns meet the issue."""

import numpy as np
import pytest

from arl.sim import road as R
from arl.sim import towns
from arl.sim.scene import GRASS, MATERIALS, ROAD, SIDEWALK


def test_pathset_matches_highway_env_lanes(rm01):
    P = rm01.paths
    for i, lane in enumerate(rm01.lanes):
        assert lane.length == pytest.approx(P.length[i])
        for s in (0.0, P.length[i] / 3, P.length[i]):
            for lat in (-1.2, 0.0, 0.8):
                x, y, yaw = P.pose(i, s, lat)
                assert np.allclose([x, y], lane.position(s, lat), atol=1e-9)
                assert np.cos(yaw - lane.heading_at(s)) == pytest.approx(1.0)
                assert np.allclose(P.local(i, x, y), lane.local_coordinates(np.array([x, y])), atol=1e-9)
                assert np.allclose(np.ravel(P.local_one(i, np.array([x]), np.array([y]))), (s, lat), atol=1e-9)
                assert np.allclose(P.pose1(i, s, lat), (x, y, yaw), atol=1e-9)


def test_town01_layout(rm01):
    sig = np.nonzero(rm01.node_signalised)[0]
    assert len(sig) >= 6
    sizes = rm01.junction_size[sig]
    assert (sizes == 4).any() and (sizes == 3).any()  # both 4-way and T junctions
    curve_nodes = ~rm01.node_signalised & (rm01.node_half == R.CURVE_RADIUS)
    assert curve_nodes.sum() >= 4
    assert all(lane.width == 3.5 for lane in rm01.lanes)
    assert (rm01.n_succ >= 1).all()  # no dead ends
    assert len(rm01.light_poles) == len(rm01.approach_lane)
    # one lane each way on every edge, on the right-hand side
    a, b = rm01.edge_lanes.T
    assert np.allclose(rm01.paths.dir[a], rm01.edge_dir)
    assert np.allclose(rm01.paths.dir[b], -rm01.edge_dir)
    off = rm01.paths.start[a] - rm01.edge_start
    lateral = rm01.edge_dir[:, 0] * off[:, 1] - rm01.edge_dir[:, 1] * off[:, 0]
    assert np.allclose(lateral, -1.75)  # right-hand traffic: half a lane right of the centreline
    assert 2700 < rm01.road_length_m < 3100


def test_every_lane_reaches_every_lane(rm01, rm02):
    for rm in (rm01, rm02):
        seen, todo = {0}, [0]
        while todo:
            for n in rm.succ[todo.pop()]:
                if n >= 0 and n not in seen:
                    seen.add(int(n))
                    todo.append(int(n))
        assert len(seen) == rm.n_lanes


def test_town02_is_a_different_smaller_town(rm01, rm02):
    assert rm02.spec.style == "town02" and rm01.spec.style == "town01"
    assert rm02.road_length_m < 0.6 * rm01.road_length_m
    assert rm02.spec.presets() == {"empty": (0, 0), "regular": (15, 100), "dense": (70, 300)}
    assert rm01.spec.presets() == {"empty": (0, 0), "regular": (20, 125), "dense": (100, 400)}


def test_generator_is_seeded_and_scales_traffic():
    a, b, c = towns.generate(3), towns.generate(3), towns.generate(4)
    assert a == b and a != c
    rm = R.build(a)
    assert rm.node_signalised.sum() >= 2
    veh, walk = a.presets()["dense"]
    expect = rm.road_length_m / towns.CARLA_TOWN01_ROAD_M
    assert veh == round(100 * expect) and walk == round(400 * expect)


def test_static_scene(rm01):
    st = towns.static_scene(rm01)
    assert st.style == "town01" and 0.1 <= st.res <= 0.2
    present = set(np.unique(st.ground).tolist())
    assert present == set(range(len(MATERIALS)))
    assert len(st.buildings) > 100
    # buildings stand on grass, never on road or sidewalk
    rows = ((st.buildings[:, 1] - st.y0) / st.res).astype(int)
    cols = ((st.buildings[:, 0] - st.x0) / st.res).astype(int)
    assert (st.ground[rows, cols] == GRASS).all()
    # lane centres are road, sidewalk paths are sidewalk
    P = rm01.paths
    x, y, _ = P.pose(np.arange(rm01.n_lanes), P.length / 2)
    assert (st.ground[((y - st.y0) / st.res).astype(int), ((x - st.x0) / st.res).astype(int)] == ROAD).mean() > 0.95
    S = rm01.sidewalks.paths
    x, y, _ = S.pose(np.arange(len(S)), S.length / 2)
    assert (st.ground[((y - st.y0) / st.res).astype(int), ((x - st.x0) / st.res).astype(int)] == SIDEWALK).all()
    # poles face the traffic they control: opposite to the approach lane's heading
    lanes = rm01.approach_lane
    _, _, yaw = P.pose(lanes, P.length[lanes])
    assert np.allclose(np.cos(st.light_poles[:, 2] - yaw), -1.0, atol=1e-5)
