"""Ground-truth labels and collisions, computed exactly as the reference defines them.

The functions are pure (arrays in, numbers out) so that each definition can be tested
on a hand-built scene, independently of traffic. Distances are between object centres,
as in the original CARLA code; "ahead within N deg" is the angle between the ego's
heading and the direction to the object. Frames and signs: docs/conventions.md.

Each hazard is one distance label read at 10 m: the nearest walker (vehicle, light)
that the hazard's rule sees, looked for out to ``RANGE_M``, so that ``labels`` in
meta.json hold the distance and the affordance is exactly ``distance < HAZARD_M``.
"""

from __future__ import annotations

import math

import numpy as np

from arl.sim.road import PathSet
from arl.sim.scene import GREEN, RED, YELLOW

HAZARD_M = 10.0
RANGE_M = 20.0  # distance labels beyond this are null: twice the hazard distance
PED_CONE = math.cos(math.radians(50))
PED_LANE_M = 2.0
LIGHT_CONE = math.cos(math.radians(50))
LOOKAHEAD_M = 5.0  # the original's next route waypoint, about 5 m ahead at 20 km/h
LIGHT_STATES = {GREEN: "green", YELLOW: "yellow", RED: "red"}


def wrap(angle):
    """An angle in [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def lane_angle(lane_yaw, car_yaw):
    """The angle from the car's heading to the lane direction (its sign:
    docs/conventions.md). Works on arrays too."""
    return wrap(car_yaw - lane_yaw)


def relative_angle(ego, target_x: float, target_y: float) -> float:
    """psi: the angle from the car's heading to the route point ``(target_x, target_y)``
    a look-ahead distance ahead (its sign: docs/conventions.md), as the original CARLA
    code computed it towards its next route waypoint. Unlike the angle to the lane
    direction it answers to the car's offset from the lane centre (a car left of the
    centre line and parallel to it has psi > 0), so a controller steering psi to 0
    holds the lane, and one fed a biased psi settles beside the centre line."""
    return wrap(ego[2] - math.atan2(target_y - ego[1], target_x - ego[0]))


def hazard(distance: float | None) -> int:
    """A hazard label from its distance label."""
    return int(distance is not None and distance < HAZARD_M)


def _nearest(d: np.ndarray) -> float | None:
    if len(d) == 0:
        return None
    m = float(d.min())
    return m if m < RANGE_M else None


def _ahead(ego, x, y, cone: float) -> np.ndarray:
    """Distances of the points; inf for those beyond ``RANGE_M`` or outside the cone."""
    dx, dy = x - ego[0], y - ego[1]
    d = np.hypot(dx, dy)
    cos = (dx * math.cos(ego[2]) + dy * math.sin(ego[2])) / np.maximum(d, 1e-9)
    return np.where((d < RANGE_M) & (cos > cone), d, np.inf)


def pedestrian_distance(paths: PathSet, lanes: list[int], ego, px, py) -> float | None:
    """The nearest walker within 50 deg of the heading and < 2 m from the centre line of
    the ego lane (``lanes``: the ego lane then the lanes it leads into); None if none
    within ``RANGE_M``."""
    if not lanes or len(px) == 0:
        return None
    d = _ahead(ego, px, py, PED_CONE)
    near = np.nonzero(np.isfinite(d))[0]
    if len(near) == 0:
        return None
    on = np.zeros(len(near), bool)
    for lane in lanes:
        s, lat = paths.local_one(lane, px[near], py[near])
        on |= (s >= -0.5) & (s <= paths.length[lane] + 0.5) & (np.abs(lat) < PED_LANE_M)
    return _nearest(d[near][on])


def vehicle_distance(ego, lanes: list[int], vx, vy, vlane) -> float | None:
    """The nearest vehicle in the ego's lane, ahead within 90 deg; None if none within
    ``RANGE_M``. ``lanes`` is the ego lane then the lane it leads into: the reference's
    "same road and lane" is one CARLA road, which runs on through a junction, and a car
    just past the junction (on our next lane id) is as much in the way as one on the
    same lane id."""
    if not lanes or len(vx) == 0:
        return None
    same = np.isin(vlane, lanes)
    return _nearest(_ahead(ego, vx[same], vy[same], 0.0)) if same.any() else None


def light_ahead(ego, ego_lane: int, lane_light: np.ndarray, poles: np.ndarray) -> tuple | None:
    """The light of the ego's approach lane, ahead within 90 deg and within ``RANGE_M``
    of its pole: (light index, distance, within 50 deg, on the right); None otherwise."""
    if ego_lane < 0:
        return None
    k = int(lane_light[ego_lane])
    if k < 0:
        return None
    dx, dy = float(poles[k, 0]) - ego[0], float(poles[k, 1]) - ego[1]
    d = math.hypot(dx, dy)
    c, s = math.cos(ego[2]), math.sin(ego[2])
    cos = (dx * c + dy * s) / max(d, 1e-9)
    if d >= RANGE_M or cos <= 0.0:
        return None
    return k, d, cos > LIGHT_CONE, c * dy - s * dx < 0


def red_light(light: tuple | None, light_state) -> int:
    """The light of ``light_ahead`` is red, < 10 m, within 50 deg, on the right."""
    if light is None:
        return 0
    k, d, in_cone, right = light
    return int(light_state[k] == RED and d < HAZARD_M and in_cone and right)


def obb_overlap(a, b) -> np.ndarray:
    """Separating-axis test of box ``a`` (cx, cy, yaw, half_l, half_w) against rows of ``b``."""
    ax, ay, ayaw, al, aw = a
    bx, by, byaw, bl, bw = (b[:, i] for i in range(5))
    dx, dy = bx - ax, by - ay
    ca, sa = math.cos(ayaw), math.sin(ayaw)
    cb, sb = np.cos(byaw), np.sin(byaw)
    sep = np.zeros(len(bx), bool)
    for ux, uy, ha in ((ca, sa, al), (-sa, ca, aw)):
        proj_b = bl * np.abs(cb * ux + sb * uy) + bw * np.abs(-sb * ux + cb * uy)
        sep |= np.abs(dx * ux + dy * uy) > ha + proj_b
    for ux, uy, hb in ((cb, sb, bl), (-sb, cb, bw)):
        proj_a = al * np.abs(ca * ux + sa * uy) + aw * np.abs(-sa * ux + ca * uy)
        sep |= np.abs(dx * ux + dy * uy) > hb + proj_a
    return ~sep


def hits_pedestrian(ego_box, px, py, radius: float = 0.3) -> bool:
    ex, ey, yaw, hl, hw = ego_box
    dx, dy = px - ex, py - ey
    c, s = math.cos(yaw), math.sin(yaw)
    return bool(np.any((np.abs(dx * c + dy * s) < hl + radius) & (np.abs(-dx * s + dy * c) < hw + radius)))


def hits_static(ego_box, solid: np.ndarray, x0: float, y0: float, res: float) -> bool:
    """Any of eight outline points of the ego inside a building footprint."""
    ex, ey, yaw, hl, hw = ego_box
    c, s = math.cos(yaw), math.sin(yaw)
    rows, cols = solid.shape
    for fl, fw in ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1)):
        px = ex + fl * hl * c - fw * hw * s
        py = ey + fl * hl * s + fw * hw * c
        col, row = int((px - x0) / res), int((py - y0) / res)
        if not (0 <= row < rows and 0 <= col < cols) or solid[row, col]:
            return True
    return False
