"""The layout rules of a grid town, in metres (right-hand traffic, one 3.5 m lane each way):

- a node of degree >= 3 is a signalised junction of half-size ``JUNCTION_HALF``; its
  connectors are straight lanes and quarter circles;
- a node of degree 2 with perpendicular arms is a curve of radius ``CURVE_RADIUS``;
- a node of degree 2 with collinear arms is a plain continuation.
"""

from __future__ import annotations

import numpy as np

LANE_WIDTH = 3.5
JUNCTION_HALF = 10.0
CURVE_RADIUS = 16.0
PASS_HALF = 2.0
SIDEWALK_OFFSET = 5.0  # pedestrians' path, from the road centreline
SIDEWALK_HALF = 1.5  # sidewalk from 3.5 m to 6.5 m off the centreline
STOP_BACK = 4.5  # stop line, metres before the end of an approach lane
# Signal heads stand at the near-right corner of the junction, LIGHT_AHEAD_M past the
# stop line, their top LIGHT_HEAD_M high (a pedestrian signal's height). Both are set by
# the red-light label (10 m from the head, 50 deg ahead): the label comes on about 6.3 m
# before a car's front reaches the line, so a car at 20 km/h that brakes when it comes on
# stops short of the line with about 2 m to spare (with the head 5 m past the line and 3 m
# high, that margin was 0.4 m: only a driver that saw the label on its very first frame
# could stop, and a learned one ran most reds, docs/results/README.md); and a car waiting
# at the line still has the whole head in its central camera's view, about 30 deg off its
# axis, so the label is never set on frames where the light cannot be seen.
LIGHT_HEAD_M = 2.0
LIGHT_AHEAD_M = 3.0
CROSSWALK_SIGMA = 2.0  # crosswalk centre, metres from the junction box edge

DIRS = np.array([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)])  # E N W S
STRAIGHT, LEFT, RIGHT = 0, 1, 2  # connector turn kinds


def left_of(v: np.ndarray) -> np.ndarray:
    """``v`` turned a quarter counter-clockwise: to its left in the world frame."""
    return np.array([-v[1], v[0]])


def right_of(v: np.ndarray) -> np.ndarray:
    """``v`` turned a quarter clockwise: to its right, the side traffic keeps to."""
    return np.array([v[1], -v[0]])
