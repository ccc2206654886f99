"""The three RGB cameras of the paper's data collection, as ``arl.sensors`` plugins.

Their crop, size, field of view, mount and yaws are the reference's, as
docs/conventions.md lists them. Rendering is pure numpy and deterministic: the same
StaticScene, FrameState and weather give the same pixels.
"""

from __future__ import annotations

import numpy as np

from arl.sim.render.camera import CameraSpec
from arl.sim.render.view import CameraView
from arl.sim.scene import FrameState, StaticScene


class Camera:
    """Forward RGB pinhole camera rigid to the ego (set ``yaw_deg`` to turn it)."""

    yaw_deg = 0.0

    def __init__(self, width: int = 200, height: int = 88, yaw_deg: float | None = None,
                 pitch_deg: float = -15.0, fov_deg: float = 100.0,
                 mount: tuple[float, float, float] = (2.0, 0.0, 1.4),
                 object_range: float = 60.0, building_range: float = 150.0,
                 oversample: float = 1.0, rain_seed: int = 0):
        spec = CameraSpec(width=width, height=height, fov_deg=fov_deg, pitch_deg=pitch_deg,
                          yaw_deg=self.yaw_deg if yaw_deg is None else yaw_deg,
                          mount=tuple(mount))
        self.view = CameraView(spec, object_range, building_range, oversample, rain_seed)

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.view.shape

    def setup(self, static: StaticScene) -> None:
        self.view.setup(static)

    def render(self, frame: FrameState, weather: str) -> np.ndarray:
        return self.view.render(frame, weather)


class Central(Camera):
    """Central RGB camera, 200x88, the paper's: FOV 100 deg, pitch -15 deg, 2.0 m ahead, 1.4 m up."""


class Left(Camera):
    """Left RGB camera, 200x88: the central one yawed 30 deg to the left (-30 deg)."""

    yaw_deg = -30.0

    def __init__(self, **params):
        params.setdefault("rain_seed", 1)
        super().__init__(**params)


class Right(Camera):
    """Right RGB camera, 200x88: the central one yawed 30 deg to the right (+30 deg)."""

    yaw_deg = 30.0

    def __init__(self, **params):
        params.setdefault("rain_seed", 2)
        super().__init__(**params)
