"""Walkers: along the sidewalk loops, over crosswalks, and jaywalking, all vectorised.

A walker on a sidewalk is one float, its position in the global loop coordinate of
:class:`arl.sim.road.Sidewalks`; crosswalk ends are a sorted array in that coordinate,
so "who walked past a crosswalk this frame" is two ``searchsorted`` calls. A walker
starts to cross (at a crosswalk with probability ``crosswalk_p``, anywhere on a
straight sidewalk at ``jaywalk_rate`` per second) only when no vehicle is closer than
``4 + 2.5 * speed`` metres: the distance a 20 km/h car needs to see the walker step
out and stop. Crossing walkers become obstacles on the lanes they stand in. A crossing
walker waits rather than walk into a vehicle (one whose outline lies on its way, within
``YIELD_M``), as people do when a car stops on the crosswalk in front of them; a car
that is merely near is not waited for. A walker held for ``TURN_BACK_S`` by a car that
waits for it in turn (it stopped with its nose on the walker's way) goes back to the
kerb it came from, as people do, and the car can go.
"""

from __future__ import annotations

import numpy as np

from arl.sim.road import LANE_WIDTH, SIDEWALK_OFFSET, RoadMap

ON_LANE_MARGIN = 1.0
YIELD_M = 0.5
WALKER_RADIUS = 0.3  # as the collision test has it
TURN_BACK_S = 3.0


class Pedestrians:
    def __init__(self, rm: RoadMap, n: int, jaywalk_rate: float = 0.002, crosswalk_p: float = 0.5):
        self.rm, self.n = rm, n
        self.jaywalk_rate, self.crosswalk_p = jaywalk_rate, crosswalk_p
        sw = rm.sidewalks
        self.sw = sw
        self.is_side = sw.side_edge >= 0
        ev = []
        for e, sigma in sw.crosswalks:
            e = int(e)
            fwd = int(np.nonzero((sw.side_edge == e) & sw.side_forward)[0][0])
            for piece, s in ((fwd, sigma), (int(sw.side_twin[fwd]), rm.edge_len[e] - sigma)):
                ev.append((sw.gstart[piece] + s, piece, s))
        ev = np.array(sorted(ev)).reshape(-1, 3)
        self.ev_g, self.ev_piece, self.ev_s = ev[:, 0], ev[:, 1].astype(np.int64), ev[:, 2]
        self.edge_left = np.stack([-rm.edge_dir[:, 1], rm.edge_dir[:, 0]], 1)

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng
        n, sw = self.n, self.sw
        p = sw.loop_len / sw.loop_len.sum()
        self.loop = rng.choice(len(p), n, p=p)
        self.u = rng.uniform(0, 1, n) * sw.loop_len[self.loop]
        self.dirn = rng.choice([-1.0, 1.0], n)
        self.speed = rng.uniform(1.0, 1.6, n)
        self.offset = rng.uniform(-1.0, 1.0, n)
        self.color = rng.integers(20, 235, (n, 3)).astype(np.uint8)
        self.crossing = np.zeros(n, bool)
        self.c_edge = np.zeros(n, np.int64)
        self.c_sigma = np.zeros(n)
        self.c_q = np.zeros(n)
        self.c_dir = np.zeros(n)
        self.c_piece = np.zeros(n, np.int64)
        self.c_s = np.zeros(n)
        self.c_wait = np.zeros(n)
        self._locate()
        self._pose()

    def _locate(self) -> None:
        g = self.sw.loop_start[self.loop] + self.u
        self.piece = np.searchsorted(self.sw.gstart, g, side="right") - 1
        self.ps = g - self.sw.gstart[self.piece]
        self.g = g

    def _pose(self) -> None:
        x, y = self.sw.paths.xy(self.piece, self.ps, self.offset)
        if self.crossing.any():
            c = self.crossing
            e = self.c_edge[c]
            pos = self.rm.edge_start[e] + self.rm.edge_dir[e] * self.c_sigma[c, None] \
                + self.edge_left[e] * self.c_q[c, None]
            x[c], y[c] = pos[:, 0], pos[:, 1]
        self.x, self.y = x, y

    @property
    def yaw(self) -> np.ndarray:
        """Walking direction; only renderers need it, so it is not kept up to date."""
        _, _, yaw = self.sw.paths.pose(self.piece, self.ps, self.offset)
        yaw = np.where(self.dirn < 0, yaw + np.pi, yaw)
        c = self.crossing
        lv = self.edge_left[self.c_edge[c]] * self.c_dir[c, None]
        yaw[c] = np.arctan2(lv[:, 1], lv[:, 0])
        return yaw

    def step(self, dt: float, movers: np.ndarray) -> None:
        """Advance walkers; ``movers`` rows are x, y, v, yaw, half length and half width
        of all vehicles, the ego included."""
        if self.n == 0:
            return
        veh_x, veh_y, veh_v = movers[0], movers[1], movers[2]
        sw = self.sw
        walk = ~self.crossing
        g_old = self.g
        self.u = np.where(walk, (self.u + self.dirn * self.speed * dt) % sw.loop_len[self.loop], self.u)
        self._locate()
        lo = np.minimum(g_old, self.g)
        hi = np.maximum(g_old, self.g)
        i0 = np.searchsorted(self.ev_g, lo)
        i1 = np.searchsorted(self.ev_g, hi)
        at_cw = np.nonzero(walk & (i1 > i0) & (hi - lo < 1.0))[0]
        at_cw = at_cw[self.rng.random(len(at_cw)) < self.crosswalk_p]
        # Bernoulli(rate * dt) per walker, drawn as "how many, then who" (almost always 0)
        k = self.rng.binomial(self.n, self.jaywalk_rate * dt)
        jay = self.rng.choice(self.n, k, replace=False) if k else at_cw[:0]
        if k:
            jay = jay[walk[jay] & self.is_side[self.piece[jay]] & (self.ps[jay] > 6.0)
                      & (self.ps[jay] < self.sw.paths.length[self.piece[jay]] - 6.0)]
            jay = jay[~np.isin(jay, at_cw)]
        ev = np.minimum(i0[at_cw], len(self.ev_g) - 1)
        start = np.concatenate([at_cw, jay])
        if len(start):
            piece = np.concatenate([self.ev_piece[ev], self.piece[jay]])
            s = np.concatenate([self.ev_s[ev], self.ps[jay]])
            self._start_crossing(start, piece, s, veh_x, veh_y, veh_v)
        cr = self.crossing
        if cr.any():
            held = cr & self._blocked(cr, dt, movers)
            self.c_wait = np.where(held, self.c_wait + dt, 0.0)
            back = np.nonzero(self.c_wait > TURN_BACK_S)[0]
            if len(back):
                self._turn_back(back)
                held[back] = False
            self.c_q = np.where(cr & ~held, self.c_q + self.c_dir * self.speed * dt, self.c_q)
            done = cr & (self.c_dir * self.c_q >= SIDEWALK_OFFSET)
            if done.any():
                self._land(np.nonzero(done)[0])
        self._pose()

    def _blocked(self, crossing: np.ndarray, dt: float, movers: np.ndarray) -> np.ndarray:
        """Crossing walkers whose way ahead runs into a vehicle (its outline grown by the
        walker's radius) within ``YIELD_M``. A walker passing clear of a bumper is not
        held, so a car that waits for it is never waited for in turn."""
        blocked = np.zeros(self.n, bool)
        c = np.nonzero(crossing)[0]
        if movers.shape[1] == 0 or len(c) == 0:
            return blocked
        x, y = self.x[c], self.y[c]
        near = (np.abs(x[:, None] - movers[0][None]) + np.abs(y[:, None] - movers[1][None])) < 8.0
        w, v = np.nonzero(near)
        if len(w) == 0:
            return blocked
        walk = self.edge_left[self.c_edge[c[w]]] * self.c_dir[c[w], None]  # unit walking direction
        cos, sin = np.cos(movers[3, v]), np.sin(movers[3, v])
        dx, dy = x[w] - movers[0, v], y[w] - movers[1, v]
        # the walker's position and direction in the vehicle's frame, then a slab test
        pos = np.stack([dx * cos + dy * sin, dy * cos - dx * sin], 1)
        d = np.stack([walk[:, 0] * cos + walk[:, 1] * sin, walk[:, 1] * cos - walk[:, 0] * sin], 1)
        half = np.stack([movers[4, v], movers[5, v]], 1) + WALKER_RADIUS
        d = np.where(np.abs(d) < 1e-9, 1e-9, d)
        t1, t2 = (-half - pos) / d, (half - pos) / d
        enter = np.minimum(t1, t2).max(1)
        leave = np.maximum(t1, t2).min(1)
        inside = enter < 0
        hits = (enter <= leave) & (leave >= 0) & (enter <= YIELD_M)
        hits &= ~inside | (np.sum(pos * d, 1) < 0)  # already touching: held only when walking inwards
        blocked[c[w[hits]]] = True
        return blocked

    def _start_crossing(self, idx, piece, s, veh_x, veh_y, veh_v) -> None:
        sw, rm = self.sw, self.rm
        e = sw.side_edge[piece]
        fwd = sw.side_forward[piece]
        sigma = np.where(fwd, s, rm.edge_len[e] - s)
        centre = rm.edge_start[e] + rm.edge_dir[e] * sigma[:, None]
        if len(veh_x):
            d = np.hypot(centre[:, 0, None] - veh_x[None], centre[:, 1, None] - veh_y[None])
            clear = np.all(d > 4.0 + 2.5 * veh_v[None], axis=1)
        else:
            clear = np.ones(len(idx), bool)
        idx, e, fwd, sigma, piece, s = idx[clear], e[clear], fwd[clear], sigma[clear], piece[clear], s[clear]
        self.crossing[idx] = True
        self.c_edge[idx] = e
        self.c_sigma[idx] = sigma
        q0 = np.where(fwd, -SIDEWALK_OFFSET, SIDEWALK_OFFSET)
        self.c_q[idx] = q0
        self.c_dir[idx] = -np.sign(q0)
        self.c_piece[idx] = sw.side_twin[piece]
        self.c_s[idx] = rm.edge_len[e] - s

    def _turn_back(self, idx) -> None:
        e = self.c_edge[idx]
        self.c_dir[idx] = -self.c_dir[idx]
        self.c_piece[idx] = self.sw.side_twin[self.c_piece[idx]]
        self.c_s[idx] = self.rm.edge_len[e] - self.c_s[idx]
        self.c_wait[idx] = 0.0

    def _land(self, idx) -> None:
        sw = self.sw
        piece = self.c_piece[idx]
        self.crossing[idx] = False
        self.loop[idx] = sw.piece_loop[piece]
        self.u[idx] = sw.gstart[piece] + self.c_s[idx] - sw.loop_start[self.loop[idx]]
        self.dirn[idx] = self.rng.choice([-1.0, 1.0], len(idx))
        self._locate()

    def road_obstacles(self):
        """(lane, s) of every crossing walker standing in (or about to enter) a lane."""
        c = np.nonzero(self.crossing)[0]
        if len(c) == 0:
            return np.zeros(0, np.int64), np.zeros(0)
        rm = self.rm
        e, q, sg = self.c_edge[c], self.c_q[c], self.c_sigma[c]
        m = ON_LANE_MARGIN
        a = (q >= -LANE_WIDTH - m) & (q <= m)
        b = (q >= -m) & (q <= LANE_WIDTH + m)
        lanes = np.concatenate([rm.edge_lanes[e[a], 0], rm.edge_lanes[e[b], 1]])
        s = np.concatenate([sg[a], rm.edge_len[e[b]] - sg[b]])
        return lanes, s
