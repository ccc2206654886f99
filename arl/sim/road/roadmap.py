"""The road map of a town: its lanes as highway-env objects and as a :class:`PathSet`,
the lane graph, junctions, signal approaches and sidewalks, as arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from arl.sim.road.layout import STOP_BACK, STRAIGHT
from arl.sim.road.paths import PathSet
from arl.sim.road.sidewalks import Sidewalks
from arl.sim.road.spec import TownSpec


@dataclass
class RoadMap:
    """All the geometry the world needs, built once per town (see :func:`arl.sim.road.builder.build`).

    What stands on it (buildings, the ground raster) is the town's content, in :mod:`arl.sim.towns`."""

    spec: TownSpec
    network: object
    lanes: list
    paths: PathSet
    is_connector: np.ndarray
    lane_turn: np.ndarray
    lane_node: np.ndarray
    lane_approach: np.ndarray
    succ: np.ndarray  # [n_lanes, 3], -1 padded
    n_succ: np.ndarray
    node_pos: np.ndarray
    node_half: np.ndarray
    node_signalised: np.ndarray
    edge_nodes: np.ndarray  # [E, 2]
    edge_start: np.ndarray  # centreline point at node a's box edge
    edge_dir: np.ndarray
    edge_len: np.ndarray  # between box edges = lane length
    edge_lanes: np.ndarray  # [E, 2] (a->b lane, b->a lane)
    approach_lane: np.ndarray
    approach_junction: np.ndarray
    approach_order: np.ndarray  # index of the approach within its junction's cycle
    junction_size: np.ndarray  # approaches per signalised node (0 elsewhere)
    light_poles: np.ndarray
    sidewalks: Sidewalks
    extent: tuple[float, float, float, float]
    lane_grid: dict = field(repr=False, default_factory=dict)
    grid_cell: float = 10.0

    @property
    def n_lanes(self) -> int:
        return len(self.paths)

    @property
    def road_length_m(self) -> float:
        """Centreline length of the road network, junction boxes included."""
        e = float(self.edge_len.sum())
        conn = self.paths.length[self.is_connector & (self.lane_turn == STRAIGHT)].sum()
        curves = self.paths.length[self.is_connector & ~self.node_signalised[self.lane_node]]
        return e + float(conn) / 2 + float(curves.sum()) / 2

    def stop_s(self, lane):
        return self.paths.length[lane] - STOP_BACK

    def lanes_near(self, x: float, y: float) -> np.ndarray:
        key = (int(math.floor(x / self.grid_cell)), int(math.floor(y / self.grid_cell)))
        return self.lane_grid.get(key, _EMPTY)


_EMPTY = np.zeros(0, np.int64)
