"""Town geometry: lanes, junctions and sidewalks of an axis-aligned grid town.

Lanes are built as highway-env ``StraightLane`` / ``CircularLane`` objects in a
``RoadNetwork`` (so that anyone can query them with the familiar API), and the same
geometry is mirrored into a :class:`PathSet` that evaluates many agents at once. The
pieces, one module each: the layout rules and dimensions (``layout``), path geometry
(``paths``), the town spec (``spec``), the road map (``roadmap``), sidewalks
(``sidewalks``) and the builder that lays them out (``builder``). What stands on the
roads (buildings, the ground raster) is in :mod:`arl.sim.towns`, which builds on this
package and is never imported by it.
"""

from arl.sim.road.builder import build
from arl.sim.road.layout import (CROSSWALK_SIGMA, CURVE_RADIUS, DIRS, JUNCTION_HALF, LANE_WIDTH, LEFT,
                                 LIGHT_AHEAD_M, LIGHT_HEAD_M, PASS_HALF, RIGHT, SIDEWALK_HALF, SIDEWALK_OFFSET,
                                 STOP_BACK, STRAIGHT)
from arl.sim.road.paths import PathSet
from arl.sim.road.roadmap import RoadMap
from arl.sim.road.sidewalks import Sidewalks
from arl.sim.road.spec import TownSpec

__all__ = ["build", "CROSSWALK_SIGMA", "CURVE_RADIUS", "DIRS", "JUNCTION_HALF", "LANE_WIDTH", "LEFT",
           "LIGHT_AHEAD_M", "LIGHT_HEAD_M", "PASS_HALF", "RIGHT", "SIDEWALK_HALF", "SIDEWALK_OFFSET", "STOP_BACK",
           "STRAIGHT", "PathSet", "RoadMap", "Sidewalks", "TownSpec"]
