"""Traffic-light phase controllers, one per signalised junction, stepped together.

Each junction gives green to one approach at a time (as CARLA's light groups do),
followed by yellow and an all-red clearance, so that no two approaches of a junction
ever hold right of way together: turning traffic needs no gap acceptance. Junctions
start at seeded random offsets in their cycle so that the town is not synchronised.
"""

from __future__ import annotations

import numpy as np

from arl.sim.road import RoadMap
from arl.sim.scene import GREEN, RED, YELLOW


class Lights:
    def __init__(self, rm: RoadMap, green_s: float = 8.0, yellow_s: float = 2.0, all_red_s: float = 2.0):
        self.green_s, self.yellow_s = green_s, yellow_s
        self.period = green_s + yellow_s + all_red_s
        self.junction = rm.approach_junction
        self.start = rm.approach_order * self.period
        self.cycle = rm.junction_size[rm.approach_junction] * self.period
        self.offset = np.zeros(len(self.junction))
        self.state = np.full(len(self.junction), RED, np.int8)
        self._next_change = -np.inf

    def reset(self, rng: np.random.Generator) -> None:
        n_junctions = int(self.junction.max()) + 1 if len(self.junction) else 0
        self.offset = rng.uniform(0, 1000.0, n_junctions)[self.junction]
        self._next_change = -np.inf

    def update(self, t: float) -> np.ndarray:
        if t < self._next_change:
            return self.state
        local = (t + self.offset) % self.cycle - self.start
        state = np.full(len(local), RED, np.int8)
        state[(local >= 0) & (local < self.green_s)] = GREEN
        state[(local >= self.green_s) & (local < self.green_s + self.yellow_s)] = YELLOW
        self.state = state
        # the next phase boundary of any light: until then the states cannot change
        edges = np.stack([-local, self.green_s - local, self.green_s + self.yellow_s - local,
                          self.cycle - self.start - local])
        self._next_change = t + float(np.min(np.where(edges > 1e-9, edges, np.inf)))
        return state
