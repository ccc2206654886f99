"""Pictures for eyes: a contact sheet of every sensor per town and weather, and a GIF.

The sheet is how rendering bugs get caught (a wrong horizon, mirrored lateral cameras,
objects in the wrong place): rows are (town, weather, frame), columns the sensors in
their physical order left, central, right, then the bev. Real towns come from the
world (``arl.sim.world.World``) when it is importable, the fixture town otherwise.
"""

from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw

from arl.sim.scene import FrameState, StaticScene, WEATHERS

SENSOR_ORDER = ("left", "central", "right", "bev")
_LABEL_W = 150


def make_sensors() -> dict:
    from arl.sim.sensor import build_sensor

    return {name: build_sensor(name)[0] for name in SENSOR_ORDER}


def world_frames(town: str, steps: tuple[int, ...], seed: int = 0, traffic: str = "regular"):
    """(static, frames at the given step counts) of an expert-driven episode."""
    from arl.sim.world import World

    world = World(town, traffic)
    world.reset(seed)
    frames, t = [], 0
    for target in sorted(steps):
        while t < target:
            world.step(world.expert_action())
            t += 1
        frames.append(world.frame_state())
    return world.static, frames


def fixture_frames(style: str, n: int):
    from arl.sim.render import fixtures

    static = fixtures.demo_scene(style)
    return static, [fixtures.demo_frame(static, time_s=1.5 * i) for i in range(n)]


def sensor_row(sensors: dict, frame: FrameState, weather: str, scale: int) -> np.ndarray:
    cams = [sensors[n].render(frame, weather) for n in SENSOR_ORDER[:3]]
    h = cams[0].shape[0] * scale
    tiles = [np.repeat(np.repeat(c, scale, 0), scale, 1) for c in cams]
    bev = Image.fromarray(sensors["bev"].render(frame, weather)).resize((h, h), Image.NEAREST)
    tiles.append(np.asarray(bev))
    gap = np.full((h, 4, 3), 255, np.uint8)
    return np.concatenate(sum(([t, gap] for t in tiles), [])[:-1], 1)


def _label(row: np.ndarray, text: str) -> np.ndarray:
    pad = Image.new("RGB", (_LABEL_W, row.shape[0]), (255, 255, 255))
    ImageDraw.Draw(pad).multiline_text((6, 6), text, fill=(0, 0, 0))
    return np.concatenate([np.asarray(pad), row], 1)


def contact_sheet(towns: list[tuple[StaticScene, list[FrameState]]],
                  weathers: tuple[str, ...] = WEATHERS, scale: int = 2) -> Image.Image:
    rows = []
    for static, frames in towns:
        sensors = make_sensors()
        for s in sensors.values():
            s.setup(static)
        for weather in weathers:
            for i, frame in enumerate(frames):
                row = sensor_row(sensors, frame, weather, scale)
                rows.append(_label(row, f"{static.name}\n{weather}\nframe {i} t={frame.time_s:.1f}s"))
                rows.append(np.full((4, rows[-1].shape[1], 3), 255, np.uint8))
        rows.append(np.full((8, rows[-1].shape[1], 3), 255, np.uint8))
    head = Image.new("RGB", (rows[0].shape[1], 20), (255, 255, 255))
    draw = ImageDraw.Draw(head)
    x = _LABEL_W
    for name, w in zip(SENSOR_ORDER, (200 * scale,) * 3 + (88 * scale,)):
        draw.text((x + 4, 4), name, fill=(0, 0, 0))
        x += w + 4
    return Image.fromarray(np.concatenate([np.asarray(head)] + rows, 0))


def episode_gif(path: str, town: str = "town01", weather: str = "clear_noon", steps: int = 200,
                every: int = 2, seed: int = 0, scale: int = 2, traffic: str = "dense") -> int:
    """An expert episode as an animated GIF at the simulator's speed; returns frames written."""
    from arl.sim.world import World

    world = World(town, traffic)
    world.reset(seed)
    sensors = make_sensors()
    for s in sensors.values():
        s.setup(world.static)
    frames = []
    for t in range(steps):
        world.step(world.expert_action())
        if t % every == 0:
            frames.append(Image.fromarray(sensor_row(sensors, world.frame_state(), weather, scale)))
    frames[0].save(path, save_all=True, append_images=frames[1:], loop=0,
                   duration=int(1000 * world.dt * every), optimize=True)
    return len(frames)
