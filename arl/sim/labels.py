"""Ground-truth affordances and collisions, computed exactly as the reference defines them.

The functions are pure (arrays in, numbers out) so that each definition can be tested
on a hand-built scene, independently of traffic. Distances are between object centres,
as in the original CARLA code; "ahead within N deg" is the angle between the ego's
heading and the direction to the object.
"""

from __future__ import annotations

import math

import numpy as np

from arl.sim.road import PathSet
from arl.sim.scene import RED

HAZARD_M = 10.0
PED_CONE = math.cos(math.radians(50))
PED_LANE_M = 2.0
LIGHT_CONE = math.cos(math.radians(50))


def relative_angle(lane_yaw: float, car_yaw: float) -> float:
    """psi = wrap(lane_yaw - car_yaw): > 0 when the nose points right of the lane."""
    return (lane_yaw - car_yaw + math.pi) % (2 * math.pi) - math.pi


LOOKAHEAD_M = 5.0


def lookahead_angle(ego, target_x: float, target_y: float) -> float:
    """The angle from the car's heading to a route point ahead, > 0 when the point lies
    left of the nose (the sign of ``relative_angle`` when the lane turns left).

    Not one of the four affordances: it is what the original CARLA code computed as the
    relative angle (towards the next waypoint), and unlike psi it also answers to the
    car's offset from the lane centre, so a controller fed a biased value settles beside
    the centre line instead of drifting off it (tools/psi_sensitivity.py measures both).
    """
    return relative_angle(math.atan2(target_y - ego[1], target_x - ego[0]), ego[2])


def _ahead(ego, x, y, cone: float):
    dx, dy = x - ego[0], y - ego[1]
    d = np.hypot(dx, dy)
    cos = (dx * math.cos(ego[2]) + dy * math.sin(ego[2])) / np.maximum(d, 1e-9)
    return (d < HAZARD_M) & (cos > cone)


def pedestrian_hazard(paths: PathSet, lanes: list[int], ego, px, py) -> int:
    """A walker < 10 m away, within 50 deg of the heading and < 2 m from the centre
    line of the ego lane (``lanes``: the ego lane then the lanes it leads into)."""
    if not lanes or len(px) == 0:
        return 0
    near = np.nonzero(_ahead(ego, px, py, PED_CONE))[0]
    if len(near) == 0:
        return 0
    for lane in lanes:
        s, lat = paths.local_one(lane, px[near], py[near])
        on = (s >= -0.5) & (s <= paths.length[lane] + 0.5) & (np.abs(lat) < PED_LANE_M)
        if on.any():
            return 1
    return 0


def vehicle_hazard(ego, lanes: list[int], vx, vy, vlane) -> int:
    """A vehicle in the ego's lane, ahead within 90 deg, < 10 m away. ``lanes`` is the
    ego lane then the lane it leads into: the reference's "same road and lane" is one
    CARLA road, which runs on through a junction, and a car just past the junction
    (on our next lane id) is as much in the way as one on the same lane id."""
    if not lanes or len(vx) == 0:
        return 0
    same = np.isin(vlane, lanes)
    if not same.any():
        return 0
    return int(np.any(_ahead(ego, vx[same], vy[same], 0.0)))


def red_light(ego, ego_lane: int, lane_light: np.ndarray, poles: np.ndarray, light_state) -> int:
    """The light of the ego's approach lane is red, < 10 m, within 50 deg, on the right."""
    if ego_lane < 0:
        return 0
    k = int(lane_light[ego_lane])
    if k < 0 or light_state[k] != RED:
        return 0
    dx, dy = float(poles[k, 0]) - ego[0], float(poles[k, 1]) - ego[1]
    d = math.hypot(dx, dy)
    if d >= HAZARD_M or d < 1e-9:
        return 0
    c, s = math.cos(ego[2]), math.sin(ego[2])
    ahead = (dx * c + dy * s) / d > LIGHT_CONE
    right = c * dy - s * dx < 0
    return int(ahead and right)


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
