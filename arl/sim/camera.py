"""The RGB camera sensor: a pinhole camera rigid to the ego, rendered in numpy.

The base of the paper's three cameras (``arl.plugins.sensors.cameras``) and of any other
camera a plugin adds (turn it with ``yaw_deg``, move it with ``mount``). By default it
is the reference camera after the dataset's crop and resize, mounted as
docs/conventions.md says. Rendering is deterministic: the same StaticScene, FrameState
and weather give the same pixels.
"""

from __future__ import annotations

import numpy as np

from arl.sim.render.rig import CameraSpec
from arl.sim.render.view import CameraView
from arl.sim.scene import FrameState, StaticScene


class Camera:
    """Forward RGB pinhole camera rigid to the ego (set ``yaw_deg`` to turn it)."""

    yaw_deg = 0.0
    dtype = np.uint8

    def __init__(self, width: int = 200, height: int = 88, yaw_deg: float | None = None,
                 pitch_deg: float = -15.0, fov_deg: float = 100.0,
                 mount: tuple[float, float, float] = (2.0, 0.0, 1.4),
                 object_range: float = 60.0, building_range: float = 150.0,
                 oversample: float = 1.0, rain_seed: int = 0):
        if yaw_deg is not None:
            self.yaw_deg = float(yaw_deg)
        spec = CameraSpec(width=width, height=height, fov_deg=fov_deg, pitch_deg=pitch_deg,
                          yaw_deg=self.yaw_deg, mount=tuple(mount))
        self.view = CameraView(spec, object_range, building_range, oversample, rain_seed)

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.view.shape

    def setup(self, static: StaticScene) -> None:
        self.view.setup(static)

    def render(self, frame: FrameState, weather: str) -> np.ndarray:
        return self.view.render(frame, weather)
