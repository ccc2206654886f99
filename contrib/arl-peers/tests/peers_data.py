"""Synthetic datasets whose poses the motion tests can check by hand.

arl's synthetic episodes (arl.data.synthetic) carry a ``labels.pose`` of their own;
these replace it with one that follows each frame's heading and speed in the simplest
way: the lane runs along +x, the car's yaw is ``-relative_angle`` (psi > 0 when the nose
points right of the lane, i.e. a clockwise, negative yaw) and its position integrates
the speed at the dataset's fps. ``poses=False`` leaves the pose out.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from arl.data.synthetic import episode
from arl.data.writer import write_manifest, write_shard

FPS = 20.0


def add_poses(frames: list[dict], x: float = 0.0, y: float = 0.0) -> None:
    for fr in frames:
        meta = fr["meta"]
        yaw = -float(meta["affordances"]["relative_angle"])
        meta["labels"]["pose"] = {"x": round(x, 4), "y": round(y, 4), "yaw": round(yaw, 5)}
        x += meta["speed"] * math.cos(yaw) / FPS
        y += meta["speed"] * math.sin(yaw) / FPS


def pose_dataset(out: Path, episodes: int = 3, frames: int = 30, seed: int = 0, poses: bool = True) -> Path:
    """One episode per shard, central camera; ``poses=False``: samples without ``labels.pose``."""
    out.mkdir(parents=True, exist_ok=True)
    shards = []
    for e in range(episodes):
        eps = episode(e, frames, np.random.default_rng([seed, e]))
        if poses:
            add_poses(eps, x=100.0 * e)
        else:
            for fr in eps:
                del fr["meta"]["labels"]["pose"]
        shards.append(write_shard(out / f"shard-{e:06d}.tar", [eps]))
    config = {"source": "arl-peers test", "episodes": episodes, "frames_per_episode": frames, "seed": seed}
    write_manifest(out, shards, fps=FPS, sensors=["central"], config=config, episodes=episodes)
    return out
