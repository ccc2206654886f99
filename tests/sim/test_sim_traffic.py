"""NPC vehicles, walkers and lights, stepped through a World with a parked ego."""

import numpy as np
import pytest

from arl.sim.lights import Lights
from arl.sim.road import STOP_BACK
from arl.sim.scene import GREEN, KERB, RED, SIDEWALK, YELLOW
from arl.sim.traffic import KINDS
from arl.sim.world import World

PARKED = np.array([0.0, 0.0, 1.0], np.float32)


@pytest.fixture(scope="module")
def run_dense():
    """Town01 dense traffic for 60 s with the ego held still, recording what matters."""
    w = World("town01", "dense", jaywalk_rate=0.01)
    w.reset(seed=7)
    t, rm = w.traffic, w.rm
    rec = {"red_runs": 0, "waits_at_red": 0, "speeds": [], "walk_ground": [], "crossings": 0,
           "kinds": set(t.kind.tolist())}
    ground = w.static.ground
    st = w.static
    for _ in range(1200):
        lane0, s0 = t.lane.copy(), t.s.copy()
        front0 = s0 + t.length / 2
        light0 = w.lights.state.copy()
        w.step(PARKED)
        same = t.lane == lane0
        light = w.traffic.lane_int[lane0, 0]
        line = rm.paths.length[lane0] - STOP_BACK
        crossed = (light >= 0) & (front0 <= line) & (~same | (t.s + t.length / 2 > line))
        rec["red_runs"] += int(np.sum(crossed & (light0[np.maximum(light, 0)] == RED)))
        rec["waits_at_red"] += int(np.sum((light >= 0) & (light0[np.maximum(light, 0)] == RED) & (t.v < 0.1)
                                          & (line - front0 < 3.0)))
        rec["speeds"].append(float(t.v.mean()))
        walk = ~w.peds.crossing
        rows = ((w.peds.y[walk] - st.y0) / st.res).astype(int)
        cols = ((w.peds.x[walk] - st.x0) / st.res).astype(int)
        rec["walk_ground"].append(np.bincount(ground[rows, cols], minlength=7))
        rec["crossings"] = max(rec["crossings"], int(w.peds.crossing.sum()))
    rec["world"] = w
    return rec


def test_npcs_stop_at_red_lights(run_dense):
    assert run_dense["waits_at_red"] > 100  # queues did form at red lights...
    assert run_dense["red_runs"] == 0  # ...and no NPC front crossed a stop line on red


def test_town_keeps_moving(run_dense):
    speeds = np.array(run_dense["speeds"])
    assert speeds[-400:].mean() > 1.5  # m/s averaged over all 100 NPCs: no gridlock
    assert run_dense["kinds"] == set(KINDS)


def test_walkers_stay_on_sidewalks_unless_crossing(run_dense):
    counts = np.sum(run_dense["walk_ground"], axis=0)
    on_walk = counts[SIDEWALK] + counts[KERB]
    assert on_walk / counts.sum() > 0.99
    assert run_dense["crossings"] >= 1
    w = run_dense["world"]
    assert w.peds.n == 400 and w.traffic.n == 100


def test_crossing_walkers_stand_in_lanes(run_dense):
    w = run_dense["world"]
    lanes, s = w.peds.road_obstacles()
    assert len(lanes) == 0 or ((s >= 0) & (s <= w.rm.paths.length[lanes])).all()


def test_stuck_vehicles_are_respawned(rm01):
    w = World("town01", "regular", walkers=0)
    w.reset(seed=1)
    t = w.traffic
    i = int(np.nonzero(t.lane_int[t.lane, 0] < 0)[0][0])  # one that no light holds back
    t.stuck[i] = t.stuck_s  # pretend it has stood still for stuck_s (it starts at rest)
    old = (t.lane[i], t.s[i])
    w.step(PARKED)
    assert (t.lane[i], t.s[i]) != old and t.stuck[i] == 0


def test_light_cycle_has_all_phases_and_one_green_per_junction(rm01):
    lights = Lights(rm01)
    lights.reset(np.random.default_rng(0))
    seen = set()
    for k in range(400):
        st = lights.update(k * 0.25)
        seen |= set(st.tolist())
        for j in np.unique(rm01.approach_junction):
            assert np.sum(st[rm01.approach_junction == j] != RED) <= 1
    assert seen == {GREEN, YELLOW, RED}


def test_frame_state_shapes():
    w = World("town02", "regular")
    w.reset(seed=0)
    w.step(PARKED)
    f = w.frame_state()
    assert f.vehicles.shape == (15, 6) and f.vehicles.dtype == np.float32
    assert f.pedestrians.shape == (100, 3) and f.pedestrian_color.shape == (100, 3)
    assert f.light_state.shape == (len(w.static.light_poles),) and f.light_state.dtype == np.int8
    assert f.ego.shape == (5,) and f.time_s == pytest.approx(0.05)
    assert len(set(f.vehicles[:, 3].round(2).tolist())) > 1  # kinds of different sizes


def _crossing_walker(rm, edge):
    """One walker half a metre off the kerb of ``edge``, crossing it at its middle, and the
    sidewalk piece it starts from."""
    from arl.sim.pedestrians import Pedestrians
    from arl.sim.road import LANE_WIDTH
    p = Pedestrians(rm, 1, jaywalk_rate=0.0, crosswalk_p=0.0)
    p.reset(np.random.default_rng(0))
    p.crossing[0], p.c_edge[0], p.c_sigma[0] = True, edge, rm.edge_len[edge] / 2
    p.c_q[0], p.c_dir[0], p.speed[0] = -LANE_WIDTH - 0.5, 1.0, 1.2  # from the right-hand kerb
    near = int(np.nonzero((p.sw.side_edge == edge) & p.sw.side_forward)[0][0])
    p.c_piece[0], p.c_s[0] = p.sw.side_twin[near], rm.edge_len[edge] / 2
    p._pose()
    return p, near


def _parked_car(rm, edge, along_m, q):
    """A 4.6 x 2 m car parked along ``edge``, ``along_m`` past its middle, ``q`` left of its centre line."""
    left = np.array([-rm.edge_dir[edge, 1], rm.edge_dir[edge, 0]])
    xy = rm.edge_start[edge] + rm.edge_dir[edge] * (rm.edge_len[edge] / 2 + along_m) + left * q
    yaw = np.arctan2(rm.edge_dir[edge, 1], rm.edge_dir[edge, 0])
    return np.array([[xy[0]], [xy[1]], [0.0], [yaw], [2.3], [1.0]])


def _cross(p, car, seconds):
    for _ in range(int(seconds / 0.05)):
        p.step(0.05, car)


@pytest.mark.parametrize("along_m, waits", [(0.0, True), (1.5, True), (3.4, False)])
def test_crossing_walker_waits_for_a_car_in_its_way_not_for_one_beside_it(rm01, along_m, waits):
    from arl.sim.road import LANE_WIDTH
    edge = int(np.argmax(rm01.edge_len))
    p, near_side = _crossing_walker(rm01, edge)
    far_side = p.sw.side_twin[near_side]
    car = _parked_car(rm01, edge, along_m, LANE_WIDTH / 2)  # in the far lane
    _cross(p, car, 4.5)  # at 1.2 m/s, 3.7 s to the car, then held (under TURN_BACK_S)
    if waits:  # held before the car's side, clear of it by at least the walker's radius
        assert p.crossing[0] and LANE_WIDTH / 2 - 1.0 - 0.3 - 0.5 <= p.c_q[0] <= LANE_WIDTH / 2 - 1.0 - 0.3
        car[0:2] += 40.0  # the car drives off: the walker goes on
    _cross(p, car, 10.0)
    assert not p.crossing[0] and p.piece[0] == far_side  # over the road and on the far sidewalk


def test_walker_held_by_a_car_that_stays_goes_back(rm01):
    from arl.sim.pedestrians import TURN_BACK_S
    from arl.sim.road import LANE_WIDTH
    edge = int(np.argmax(rm01.edge_len))
    p, near_side = _crossing_walker(rm01, edge)
    car = _parked_car(rm01, edge, 0.0, LANE_WIDTH / 2)  # stays: say it waits for the walker
    _cross(p, car, TURN_BACK_S + 10.0)
    assert not p.crossing[0] and p.piece[0] == near_side
