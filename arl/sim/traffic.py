"""NPC vehicles: cars, vans, motorbikes and bicycles, stepped as one set of arrays.

Every NPC sits on a lane at arc length ``s`` and drives an IDM law along it; its next
lane is drawn when it enters a lane, so its route is always known one lane ahead. The
leader of every vehicle is found at once by sorting all obstacles (vehicles, the ego,
crossing pedestrians) on the key ``lane * KEY + s`` and a ``searchsorted``: O(N log N)
per frame instead of highway-env's O(N^2) Python neighbour search.

Stop lines: a vehicle stops for a red light, for a yellow one it can still stop
for, and while another approach still has vehicles inside the junction (the clearance
rule that, with one-approach-at-a-time lights, keeps junctions free of conflicts).
A vehicle that has not moved for ``stuck_s`` on a green light (a collision or a
gridlock) is respawned elsewhere, out of the ego's way, so the town never locks up.
"""

from __future__ import annotations

import numpy as np

from arl.sim.road import LEFT, RIGHT, STOP_BACK, RoadMap
from arl.sim.scene import BICYCLE, CAR, GREEN, MOTORBIKE, VAN, YELLOW

KEY = 1.0e4
# kind: (probability, length, width, height, desired speed range m/s)
KINDS = {
    CAR: (0.6, 4.5, 1.9, 1.5, (6.0, 8.5)),
    VAN: (0.15, 5.3, 2.1, 2.3, (5.5, 8.0)),
    MOTORBIKE: (0.15, 2.1, 0.8, 1.5, (6.5, 9.0)),
    BICYCLE: (0.1, 1.8, 0.6, 1.7, (3.5, 5.0)),
}
PALETTE = np.array([[200, 30, 30], [30, 60, 180], [230, 230, 230], [20, 20, 20], [120, 120, 130],
                    [220, 180, 40], [40, 140, 60], [150, 40, 160], [240, 120, 20], [90, 60, 40]], np.uint8)
TURN_SPEED = 4.5
A_MAX, B_COMF, HEADWAY, S0 = 2.0, 3.0, 1.2, 2.0
IDM_K = 1 / (2 * np.sqrt(A_MAX * B_COMF))


class Traffic:
    def __init__(self, rm: RoadMap, n: int, stuck_s: float = 20.0):
        self.rm, self.n, self.stuck_s = rm, n, stuck_s
        self.road_lanes = np.nonzero(~rm.is_connector)[0]
        lengths = rm.paths.length[self.road_lanes]
        self.lane_p = lengths / lengths.sum()
        self.is_turn = rm.is_connector & ((rm.lane_turn == LEFT) | (rm.lane_turn == RIGHT))
        light_of = np.where(rm.is_connector, -1, rm.lane_approach)
        # per lane: its light, the junction it gates and its approach's turn in the
        # cycle (for the clearance rule), whether it is a turn; gathered in one go
        gate_order = np.where(light_of >= 0, rm.approach_order[np.maximum(light_of, 0)], 0)
        self.lane_int = np.column_stack([light_of, np.where(light_of >= 0, rm.lane_node, -1),
                                         gate_order, self.is_turn]).astype(np.int64)
        self.in_box = rm.is_connector & (rm.lane_approach >= 0)
        self.lane_node = rm.lane_node
        self.lane_order = np.where(rm.lane_approach >= 0, rm.approach_order[np.maximum(rm.lane_approach, 0)], 0)
        self.arange = np.arange(n)

    def reset(self, rng: np.random.Generator, avoid_xy) -> None:
        self.rng = rng
        n = self.n
        probs = np.array([k[0] for k in KINDS.values()])
        self.kind = rng.choice(np.array(list(KINDS)), n, p=probs).astype(np.int32)
        spec = np.array([KINDS[k][1:4] for k in self.kind]).reshape(n, 3)
        self.length, self.width, self.height = spec[:, 0], spec[:, 1], spec[:, 2]
        lo = np.array([KINDS[k][4][0] for k in self.kind])
        hi = np.array([KINDS[k][4][1] for k in self.kind])
        self.v0 = rng.uniform(lo, hi) if n else np.zeros(0)
        self.color = PALETTE[rng.integers(0, len(PALETTE), n)]
        self.lane = np.zeros(n, np.int64)
        self.s = np.zeros(n)
        self.v = np.zeros(n)
        self.next = np.zeros(n, np.int64)
        self.stuck = np.zeros(n)
        for i in range(n):
            self._place(i, avoid_xy)
        self.x, self.y, self.yaw = self.rm.paths.pose(self.lane, self.s)

    def _place(self, i: int, avoid_xy, min_ego_m: float = 25.0) -> None:
        """Put vehicle ``i`` on a free stretch of a random road lane, away from the ego."""
        rm = self.rm
        for _ in range(200):
            lane = int(self.rng.choice(self.road_lanes, p=self.lane_p))
            s = float(self.rng.uniform(3, rm.paths.length[lane] - 3))
            x, y, _ = rm.paths.pose(lane, s)
            if np.hypot(x - avoid_xy[0], y - avoid_xy[1]) < min_ego_m:
                continue
            others = (self.lane == lane) & (np.arange(self.n) != i) & (self.s > 0)
            if np.any(np.abs(self.s[others] - s) < 10.0):
                continue
            break
        self.lane[i], self.s[i], self.v[i], self.stuck[i] = lane, s, 0.0, 0.0
        self.next[i] = self._draw_next(np.array([lane]))[0]

    def _draw_next(self, lanes: np.ndarray) -> np.ndarray:
        k = (self.rng.random(len(lanes)) * self.rm.n_succ[lanes]).astype(np.int64)
        return self.rm.succ[lanes, k]

    def step(self, dt: float, light_state, ego, ped_lane, ped_s, occupancy) -> None:
        """Advance all NPCs by ``dt``.

        ``ego`` = (x, y, yaw, v, length, width, lane, s) with lane -1 when the ego is
        off the lanes (its key is then negative and matches no lane); ``occupancy[j, a]`` counts vehicles
        inside junction j that came from approach a.
        """
        if self.n == 0:
            return
        plen = self.rm.paths.length
        half = self.length / 2
        ex, ey, eyaw, ev, elen, ewid, elane, es = ego
        lane, nxt_lane, v = self.lane, self.next, self.v
        lane_len = plen[lane]
        light, junction, gate_order, turn = self.lane_int[lane].T
        # obstacles (rear bumpers of vehicles, the ego, crossing walkers), sorted by lane;
        # a +inf sentinel at the end makes every searchsorted index valid
        base = lane * KEY
        key = np.concatenate([base + (self.s - half), ped_lane * KEY + ped_s, [elane * KEY + es - elen / 2, np.inf]])
        ob_v = np.concatenate([v, np.zeros(len(ped_s)), [ev, 0.0]])
        order = np.argsort(key)
        key = key[order]
        ob_v = ob_v[order]
        front = self.s + half
        i1 = np.searchsorted(key, base + front + 1e-6)
        k1 = key[i1] - base
        same = k1 < KEY / 2
        rem = lane_len - front
        nbase = nxt_lane * KEY
        i2 = np.searchsorted(key, nbase - 50.0)
        k2 = key[i2] - nbase
        in_next = k2 < KEY / 2
        gap = np.where(same, k1 - front, np.where(in_next, rem + k2, np.inf))
        lead_v = np.where(same, ob_v[i1], np.where(in_next, ob_v[i2], v))

        # the ego seen through the windscreen (covers junction boxes and off-lane egos)
        near = np.nonzero(np.abs(ex - self.x) + np.abs(ey - self.y) < 22.0)[0]
        if len(near):
            dx, dy = ex - self.x[near], ey - self.y[near]
            c, s_ = np.cos(self.yaw[near]), np.sin(self.yaw[near])
            lon = dx * c + dy * s_
            seen = (lon > 0) & (np.abs(dy * c - dx * s_) < (self.width[near] + ewid) / 2 + 0.6)
            ego_gap = np.where(seen, lon - half[near] - elen / 2, np.inf)
            closer = ego_gap < gap[near]
            gap[near[closer]] = ego_gap[closer]
            lead_v[near[closer]] = 0.0

        # stop lines: red, a yellow it can stop for, or a junction still busy
        has = light >= 0
        st = light_state[np.maximum(light, 0)]
        to_line = rem - STOP_BACK
        v2 = v * v
        stop = has & (st != GREEN) & (to_line > -0.5) & ~((st == YELLOW) & (to_line < v2 / (2 * B_COMF)))
        if occupancy.size:
            occ = occupancy[np.maximum(junction, 0)]
            others = occ.sum(1) - occ[self.arange, gate_order]
            stop |= has & (others > 0) & (to_line > v2 / 12.0)
        line_gap = np.where(stop, to_line + 0.5, np.inf)
        lead_v = np.where(line_gap < gap, 0.0, lead_v)
        gap = np.minimum(gap, line_gap)

        v0 = np.where((turn > 0) | ((self.lane_int[nxt_lane, 3] > 0) & (rem < 15.0)),
                      np.minimum(self.v0, TURN_SPEED), self.v0)
        s_star = S0 + np.maximum(0.0, v * HEADWAY + v * (v - lead_v) * IDM_K)
        acc = A_MAX * (1 - (v / v0) ** 4 - (s_star / np.maximum(gap, 0.1)) ** 2)
        self.v = v = np.maximum(0.0, v + np.clip(acc, -9.0, A_MAX) * dt)
        self.s = self.s + v * dt
        over = np.nonzero(self.s > lane_len)[0]
        if len(over):
            self.s[over] -= lane_len[over]
            lane[over] = nxt_lane[over]
            nxt_lane[over] = self._draw_next(lane[over])
            light[over] = self.lane_int[lane[over], 0]
            has = light >= 0

        self.stuck = np.where((v < 0.3) & ~(has & (st != GREEN)), self.stuck + dt, 0.0)
        if (self.stuck > self.stuck_s).any():
            for i in np.nonzero(self.stuck > self.stuck_s)[0]:
                self._place(int(i), (ex, ey), min_ego_m=40.0)
        self.x, self.y, self.yaw = self.rm.paths.pose(lane, self.s)

    def occupancy(self, n_nodes: int, n_approaches_max: int) -> np.ndarray:
        """[node, approach order] counts of NPCs past a stop line and not yet out of
        the junction box."""
        occ = np.zeros((n_nodes, n_approaches_max), np.int32)
        if self.n:
            lane = self.lane
            past_line = (self.lane_int[lane, 0] >= 0) & (
                self.s + self.length / 2 > self.rm.paths.length[lane] - STOP_BACK)
            inside = np.nonzero(self.in_box[lane] | past_line)[0]
            if len(inside):
                np.add.at(occ, (self.lane_node[lane[inside]], self.lane_order[lane[inside]]), 1)
        return occ
