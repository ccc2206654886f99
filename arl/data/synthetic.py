"""Synthetic episodes in the contract's format, for tests and a first run without a simulator.

The images are not a driving simulation; they are made so that the labels can be
learned from them (the road's vanishing point moves with the heading angle, a red disc
means a red light, a box ahead a vehicle hazard, a thin figure a pedestrian), which is
what loader, objective and probe tests need. Real data comes from ``arl-collect``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from arl.sim.sensor import SensorSpec, sensor_spec

from arl.words import COMMANDS

from .format import DatasetError
from .writer import write_manifest, write_shard

H, W = 88, 200  # the paper's camera image, which these frames imitate
_rows, _cols = np.mgrid[0:H, 0:W].astype(np.float32)


def render(psi: float, speed: float, hazards: tuple[int, int, int], cam_yaw: float,
           rng: np.random.Generator) -> np.ndarray:
    """One 88x200 frame whose content follows the labels (see the module docstring)."""
    img = np.empty((H, W, 3), np.uint8)
    horizon = 30
    img[:horizon] = (135, 170, 210)
    img[horizon:] = (70, 110, 60)
    vp = W / 2 + (psi - cam_yaw) * 160.0  # the road's vanishing point lies where psi points
    t = np.clip((_rows - horizon) / (H - horizon), 0, 1)
    centre = vp + (W / 2 - vp) * t * 0.2
    half = 4 + 90 * t
    road = (np.abs(_cols - centre) < half) & (_rows >= horizon)
    img[road] = (90, 90, 95)
    marking = (np.abs(_cols - centre) < 1 + 2 * t) & (_rows >= horizon) & ((_rows.astype(int) // 4) % 2 == 0)
    img[marking] = (230, 230, 230)
    ped, veh, red = hazards
    if veh:
        img[45:70, 85:115] = (30, 60, 160)
    if ped:
        img[40:72, 140:146] = (200, 60, 40)
    if red:
        d = (_rows - 14) ** 2 + (_cols - 170) ** 2 < 16
        img[d] = (230, 20, 20)
    noise = rng.integers(0, 12, size=(H, W, 1), dtype=np.uint8)
    return np.clip(img.astype(np.int16) + noise, 0, 255).astype(np.uint8)


def episode(index: int, frames: int, rng: np.random.Generator, cameras=("central",),
            fps: float = 20.0) -> list[dict]:
    """One episode with smooth heading, speed and action signals and occasional hazards;
    ``labels`` hold a few of the simulator's (pose, hazard distances, light state).
    ``cameras``: sensor names (their yaw turns the road) or SensorSpecs."""
    yaws = {spec.name: np.radians(spec.yaw_deg or 0.0) for spec in synthetic_sensors(cameras).values()}
    psi = 0.0
    x, y, yaw = 0.0, 0.0, float((index * 0.7 + np.pi) % (2 * np.pi) - np.pi)
    speed = rng.uniform(0, 6)
    command = COMMANDS[rng.integers(len(COMMANDS))]
    hazard_until = -1
    hazards = (0, 0, 0)
    out = []
    for f in range(frames):
        psi = float(np.clip(0.95 * psi + rng.normal(0, 0.03), -0.6, 0.6))
        if f > hazard_until and rng.random() < 0.03:
            kind = rng.integers(3)
            hazards = tuple(int(i == kind) for i in range(3))
            hazard_until = f + int(rng.integers(10, 40))
        elif f > hazard_until:
            hazards = (0, 0, 0)
        braking = any(hazards)
        steer = float(np.clip(1.5 * psi, -1, 1))
        throttle = 0.0 if braking else float(np.clip(0.5 + 0.1 * (5.6 - speed), 0, 1))
        brake = 1.0 if braking else 0.0
        speed = float(max(0.0, speed + (throttle * 2.0 - brake * 6.0 - 0.3) / fps))
        yaw = float((yaw - 0.5 * speed * psi / fps + np.pi) % (2 * np.pi) - np.pi)
        x, y = x + speed * np.cos(yaw) / fps, y + speed * np.sin(yaw) / fps
        ped, veh, red = hazards
        meta = {"episode": index, "frame": f, "time_s": round(f / fps, 4), "town": "synthetic",
                "weather": "clear_noon", "traffic": "regular", "policy": "expert",
                "speed": round(speed, 4), "command": command,
                "action": {"steer": round(steer, 4), "throttle": round(throttle, 4), "brake": brake},
                "affordances": {"pedestrian_hazard": hazards[0], "vehicle_hazard": hazards[1],
                                "red_light": hazards[2], "relative_angle": round(psi, 5)},
                "collision": False,
                "labels": {"lane_angle": round(psi, 5),
                           "pose": {"x": round(x, 3), "y": round(y, 3), "yaw": round(yaw, 5)},
                           "pedestrian_distance": 8.0 if ped else None, "vehicle_distance": 8.0 if veh else None,
                           "light_distance": 8.0 if red else None, "light_state": "red" if red else "none",
                           "route_progress": round(f / frames, 5)}}
        images = {cam: render(psi, speed, hazards, yaw, rng) for cam, yaw in yaws.items()}
        out.append({"images": images, "meta": meta})
    return out


def make_dataset(out_dir: str | Path, episodes: int = 4, frames_per_episode: int = 50,
                 episodes_per_shard: int = 1, cameras=("central",), seed: int = 0) -> dict:
    """Write a complete synthetic dataset folder; returns its manifest."""
    sensors = synthetic_sensors(cameras)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    shards = []
    for s, first in enumerate(range(0, episodes, episodes_per_shard)):
        eps = [episode(e, frames_per_episode, np.random.default_rng([seed, e]), cameras)
               for e in range(first, min(first + episodes_per_shard, episodes))]
        shards.append(write_shard(out / f"shard-{s:06d}.tar", eps,
                                  shapes={n: spec.shape for n, spec in sensors.items()}))
    config = {"source": "synthetic", "episodes": episodes, "frames_per_episode": frames_per_episode,
              "cameras": list(sensors), "seed": seed}
    return write_manifest(out, shards, fps=20.0, sensors=list(sensors), sensor_specs=sensors, config=config,
                          episodes=episodes)


def synthetic_sensors(cameras) -> dict[str, SensorSpec]:
    """The specs of ``cameras`` (names of installed sensors, or specs): cameras of the
    paper's image size, which these frames are drawn at."""
    specs = {}
    for cam in cameras:
        spec = cam if isinstance(cam, SensorSpec) else sensor_spec(cam)
        if spec.shape != (H, W, 3):
            raise DatasetError(f"synthetic data draws {H}x{W} RGB camera images; sensor '{spec.name}' "
                               f"declares {spec.shape}")
        specs[spec.name] = spec
    return specs
