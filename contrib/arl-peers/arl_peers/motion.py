"""The car's motion between two frames, from the poses the simulator writes.

Convention (written once): ``meta["labels"]["pose"] = {"x", "y", "yaw"}`` in the
town's right-handed frame (x east, y north, metres; yaw counter-clockwise from +x,
radians), from dataset format version 2. The motion from t to t+k is expressed in the
car's frame at t: ``dx`` forward, ``dy`` to the left (metres), ``dyaw`` > 0 a turn to
the left (radians, wrapped to [-pi, pi)). arl's steer is > 0 to the right, so a
steady right turn has steer > 0 and dyaw < 0.
"""

from __future__ import annotations

import math

import torch

from arl.api import DatasetError

POSE_KEY = "labels.pose"


def pose_of(meta: dict, key: str, url: str | None) -> tuple[float, float, float]:
    """(x, y, yaw) of one sample; a one-line error naming the sample when it has none."""
    pose = (meta.get("labels") or {}).get("pose")
    try:
        return float(pose["x"]), float(pose["y"]), float(pose["yaw"])
    except (TypeError, KeyError, ValueError):
        where = f"{url or '?'}: sample '{key}'"
        what = "has no" if pose is None else f"has an unreadable ({pose!r})"
        raise DatasetError(f"{where}: meta.json {what} '{POSE_KEY}', which objective=ego_motion needs; "
                           f"collect the data again with arl >= format version 2") from None


def poses(view: dict) -> torch.Tensor:
    """[B, 3] poses of a collated batch of views (their ``meta``, ``key`` and ``url``)."""
    return torch.tensor([pose_of(m, k, u) for m, k, u in zip(view["meta"], view["key"], view["url"])],
                        dtype=torch.float64)


def relative_motion(pose_t: torch.Tensor, pose_tk: torch.Tensor) -> torch.Tensor:
    """[B, 3] (dx, dy, dyaw) of ``pose_tk`` in the car's frame at ``pose_t`` (both [B, 3])."""
    x, y, yaw = pose_t.unbind(1)
    ddx, ddy = pose_tk[:, 0] - x, pose_tk[:, 1] - y
    cos, sin = torch.cos(yaw), torch.sin(yaw)
    dyaw = torch.remainder(pose_tk[:, 2] - yaw + math.pi, 2 * math.pi) - math.pi
    return torch.stack([cos * ddx + sin * ddy, -sin * ddx + cos * ddy, dyaw], 1)


def motion_targets(batch: dict) -> torch.Tensor:
    """float32 [B, 3] motion from each pair's t to its t+k (a (t, t+k) pair batch)."""
    return relative_motion(poses(batch["t"]), poses(batch["tk"])).float()
