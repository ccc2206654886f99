"""A small synthetic town and frames for tests, benchmarks and pictures.

A 3x3 grid of two-lane roads (right-hand traffic) with kerbs, sidewalks, dashed centre
lines, zebra crossings and stop lines at every junction, a light per approach and rows
of buildings: enough of every material and object kind to check the renderer without
the real towns, and fully determined by ``seed``.
"""

from __future__ import annotations

import numpy as np

from arl.sim.scene import (BICYCLE, CAR, CROSSWALK, GRASS, GREEN, KERB, LANE_MARKING, MOTORBIKE,
                           RED, ROAD, SIDEWALK, STOP_LINE, VAN, FrameState, StaticScene)

ROADS = (-80.0, 0.0, 80.0)  # centre lines of the x-roads (y = c) and y-roads (x = c)
HALF, KERB_W, WALK_W = 3.5, 0.3, 3.0
EXTENT, RES = 130.0, 0.1
SIZES = {CAR: (4.5, 1.9, 1.5), VAN: (5.2, 2.1, 2.3), MOTORBIKE: (2.1, 0.8, 1.5),
         BICYCLE: (1.8, 0.6, 1.7)}
LIGHT_HEIGHT = 3.2


def _nearest(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance to the nearest road centre and the signed offset from it."""
    roads = np.array(ROADS)
    off = v[:, None] - roads
    near = np.argmin(np.abs(off), 1)
    signed = off[np.arange(len(v)), near]
    return np.abs(signed), signed


def _ground() -> tuple[np.ndarray, float]:
    n = int(2 * EXTENT / RES)
    c = -EXTENT + (np.arange(n) + 0.5) * RES
    dx1, sx1 = _nearest(c)  # per column: to the nearest road along y (x = const)
    dx, sx, x = dx1[None, :], sx1[None, :], c[None, :]
    dy, sy, y = dx1[:, None], sx1[:, None], c[:, None]  # rows grow with y (row 0 south)
    zone = HALF + KERB_W + WALK_W
    d = np.minimum(dx, dy)
    g = np.full((n, n), GRASS, np.uint8)
    g[d < zone] = SIDEWALK
    g[d < HALF + KERB_W] = KERB
    g[d < HALF] = ROAD
    junction = (dx < zone) & (dy < zone)
    g[junction] = ROAD
    # dashed centre lines, away from the junctions
    dash_x, dash_y = np.mod(x, 6.0) < 3.0, np.mod(y, 6.0) < 3.0
    g[(dy < 0.08) & dash_x & (dx > zone + 4.0)] = LANE_MARKING
    g[(dx < 0.08) & dash_y & (dy > zone + 4.0)] = LANE_MARKING
    # zebra crossings just outside each junction, stop lines before them on the way in
    g[(dy < HALF) & (dx > zone) & (dx < zone + 3.0) & (np.mod(y, 1.0) < 0.5)] = CROSSWALK
    g[(dx < HALF) & (dy > zone) & (dy < zone + 3.0) & (np.mod(x, 1.0) < 0.5)] = CROSSWALK
    g[(dx > zone + 3.3) & (dx < zone + 3.7) & (dy < HALF) & (sx * sy > 0)] = STOP_LINE
    g[(dy > zone + 3.3) & (dy < zone + 3.7) & (dx < HALF) & (sx * sy < 0)] = STOP_LINE
    return g, -EXTENT


def _buildings(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    out = []
    edges = [-EXTENT] + list(ROADS) + [EXTENT]
    set_back = HALF + KERB_W + WALK_W + 1.5
    for i in range(len(edges) - 1):
        for j in range(len(edges) - 1):
            x0, x1 = edges[i] + set_back, edges[i + 1] - set_back
            y0, y1 = edges[j] + set_back, edges[j + 1] - set_back
            if i == 0 or i == len(edges) - 2:  # outer blocks: keep the map's rim open
                x0, x1 = (x1 - 40, x1) if i == 0 else (x0, x0 + 40)
            if j == 0 or j == len(edges) - 2:
                y0, y1 = (y1 - 40, y1) if j == 0 else (y0, y0 + 40)
            for along, (a0, a1), fixed, depth_sign in ((0, (x0, x1), y0, 1), (0, (x0, x1), y1, -1),
                                                        (1, (y0, y1), x0, 1), (1, (y0, y1), x1, -1)):
                pos = a0 + 6.0
                while pos < a1 - 10:
                    length = rng.uniform(8, 18)
                    depth = rng.uniform(8, 14)
                    centre_a = pos + length / 2
                    centre_f = fixed + depth_sign * depth / 2
                    cx, cy = (centre_a, centre_f) if along == 0 else (centre_f, centre_a)
                    hl, hw = (length / 2, depth / 2) if along == 0 else (depth / 2, length / 2)
                    out.append((cx, cy, hl, hw, 0.0, rng.uniform(6, 24)))
                    pos += length + rng.uniform(1.5, 5)
    b = np.asarray(out, np.float32)
    return b, rng.integers(0, 6, len(b)).astype(np.int32)


def _lights() -> np.ndarray:
    """One light per junction approach, on the approaching lane's right, facing it."""
    out = []
    zone = HALF + KERB_W + WALK_W
    for jx in ROADS:
        for jy in ROADS:
            # (heading of the traffic it controls): the head faces against it
            for heading in (0.0, np.pi / 2, np.pi, -np.pi / 2):
                fx, fy = np.cos(heading), np.sin(heading)
                rx, ry = fy, -fx  # right of that traffic
                px = jx - fx * (zone + 0.5) + rx * (HALF + KERB_W + 0.6)
                py = jy - fy * (zone + 0.5) + ry * (HALF + KERB_W + 0.6)
                out.append((px, py, heading + np.pi, LIGHT_HEIGHT))
    return np.asarray(out, np.float32)


def demo_scene(style: str = "town01", seed: int = 0) -> StaticScene:
    ground, origin = _ground()
    buildings, styles = _buildings(np.random.default_rng(seed))
    return StaticScene(name=f"demo_{style}", ground=ground, x0=origin, y0=origin, res=RES,
                       buildings=buildings, building_style=styles, light_poles=_lights(), style=style)


def light_states(static: StaticScene, time_s: float) -> np.ndarray:
    """x-going approaches green for 10 s, then red while y-going ones are green."""
    heading = np.mod(static.light_poles[:, 2] - np.pi, np.pi)
    x_going = np.abs(np.sin(heading)) < 0.5
    x_phase = np.mod(time_s, 20.0) < 10.0
    return np.where(x_going == x_phase, GREEN, RED).astype(np.int8)


def _lane_pose(rng, n):
    """Random poses on the lanes: (x, y, yaw) with right-hand traffic."""
    road = rng.choice(np.array(ROADS), n)
    along = rng.uniform(-EXTENT + 5, EXTENT - 5, n)
    forward = rng.random(n) < 0.5
    on_x = rng.random(n) < 0.5
    off = np.where(forward, -HALF / 2, HALF / 2)
    x = np.where(on_x, along, road - off)
    y = np.where(on_x, road + off, along)
    yaw = np.where(on_x, np.where(forward, 0.0, np.pi), np.where(forward, np.pi / 2, -np.pi / 2))
    return x, y, yaw


def _sidewalk_pose(rng, n):
    road = rng.choice(np.array(ROADS), n)
    along = rng.uniform(-EXTENT + 5, EXTENT - 5, n)
    side = np.where(rng.random(n) < 0.5, -1.0, 1.0) * (HALF + KERB_W + WALK_W / 2)
    on_x = rng.random(n) < 0.5
    yaw = np.where(on_x, 0.0, np.pi / 2) + np.where(rng.random(n) < 0.5, 0.0, np.pi)
    return np.where(on_x, along, road + side), np.where(on_x, road + side, along), yaw


def traffic(static: StaticScene, n_vehicles: int, n_pedestrians: int, seed: int = 0,
            ego=(-30.0, -HALF / 2, 0.0, 5.0, 4.5), time_s: float = 0.0) -> FrameState:
    """A frame with randomly placed vehicles on lanes and pedestrians on sidewalks."""
    rng = np.random.default_rng(seed)
    f = FrameState.empty(ego=ego, n_lights=len(static.light_poles))
    x, y, yaw = _lane_pose(rng, n_vehicles)
    kind = rng.choice(np.array([CAR, CAR, CAR, VAN, MOTORBIKE, BICYCLE]), n_vehicles).astype(np.int32)
    size = np.array([SIZES[k] for k in kind], np.float32).reshape(-1, 3)
    f.vehicles = np.column_stack([x, y, yaw, size]).astype(np.float32)
    f.vehicle_kind = kind
    f.vehicle_color = rng.integers(20, 235, (n_vehicles, 3)).astype(np.uint8)
    px, py, pyaw = _sidewalk_pose(rng, n_pedestrians)
    f.pedestrians = np.column_stack([px, py, pyaw]).astype(np.float32)
    f.pedestrian_color = rng.integers(30, 230, (n_pedestrians, 3)).astype(np.uint8)
    f.light_state = light_states(static, time_s)
    f.time_s = time_s
    return f


def demo_frame(static: StaticScene, time_s: float = 0.0) -> FrameState:
    """A hand-placed scene seen from the ego driving east towards the centre junction."""
    ego = (-30.0 + 5.0 * time_s, -HALF / 2, 0.0, 5.0, 4.5)
    f = FrameState.empty(ego=ego, n_lights=len(static.light_poles))
    f.vehicles = np.array([
        (-14.0 + 5.0 * time_s, -HALF / 2, 0.0, *SIZES[CAR]),  # ahead in the ego lane
        (-6.0, HALF / 2, np.pi, *SIZES[VAN]),  # oncoming
        (2.0, 12.0, -np.pi / 2, *SIZES[CAR]),  # waiting at the junction, crossing road
        (-40.0, HALF / 2, np.pi, *SIZES[MOTORBIKE]),
        (12.0, -HALF / 2, 0.0, *SIZES[BICYCLE]),
    ], np.float32)
    f.vehicle_kind = np.array([CAR, VAN, CAR, MOTORBIKE, BICYCLE], np.int32)
    f.vehicle_color = np.array([(200, 30, 30), (230, 230, 230), (30, 60, 170), (20, 20, 20),
                                (40, 140, 60)], np.uint8)
    walk = HALF + KERB_W + WALK_W / 2
    f.pedestrians = np.array([(-20.0, -walk, 0.0), (-18.0, walk, np.pi), (-8.0, -1.0, np.pi / 2),
                              (-25.0, -walk, 0.0), (6.0, walk, 0.0)], np.float32)
    f.pedestrian_color = np.array([(200, 60, 40), (40, 80, 200), (230, 200, 40), (90, 90, 90),
                                   (160, 40, 160)], np.uint8)
    f.light_state = light_states(static, time_s)
    f.time_s = time_s
    return f


def open_scene(buildings=(), lights=(), style: str = "town01") -> StaticScene:
    """A straight east-west road through grass, 200 m x 100 m, with what a test needs.

    ``buildings``: rows of (cx, cy, half_length, half_width, yaw, height);
    ``lights``: rows of (x, y, facing_yaw, height).
    """
    res = 0.2
    g = np.full((int(100 / res), int(200 / res)), GRASS, np.uint8)
    y = -50 + (np.arange(g.shape[0]) + 0.5) * res
    g[np.abs(y) < HALF] = ROAD
    b = np.asarray(buildings, np.float32).reshape(-1, 6)
    return StaticScene(name=f"open_{style}", ground=g, x0=-100.0, y0=-50.0, res=res, buildings=b,
                       building_style=np.zeros(len(b), np.int32),
                       light_poles=np.asarray(lights, np.float32).reshape(-1, 4), style=style)


def with_vehicles(frame: FrameState, rows, colors, kinds=None) -> FrameState:
    """``frame`` with vehicles (x, y, yaw, length, width, height) of the given colours."""
    v = np.asarray(rows, np.float32).reshape(-1, 6)
    frame.vehicles = v
    frame.vehicle_color = np.asarray(colors, np.uint8).reshape(-1, 3)
    frame.vehicle_kind = np.full(len(v), CAR, np.int32) if kinds is None else np.asarray(kinds, np.int32)
    return frame
