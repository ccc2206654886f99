"""Bird's-eye view sensor: the ego-centred semantic map as an ``arl.sensors`` plugin."""

from __future__ import annotations

import numpy as np

from arl.sim.render.topdown import TopDown
from arl.sim.scene import FrameState, StaticScene


class BEV:
    """Top-down semantic map, 192x192 at 0.25 m/px (48 m square), ego at the centre pointing up.

    Ground materials in the town's colours, buildings dark, vehicles blue, pedestrians
    magenta, lights in their state's colour, the ego white; the weather is ignored.
    ``ego_row`` moves the ego down the image (e.g. 144 to see 36 m ahead).
    It is no camera: ``yaw_deg`` None keeps a frame's action and angles as they are.
    """

    yaw_deg = None
    dtype = np.uint8

    def __init__(self, size: int = 192, resolution: float = 0.25, ego_row: float | None = None):
        self.view = TopDown(size, resolution, ego_row)

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.view.shape

    def setup(self, static: StaticScene) -> None:
        self.view.setup(static)

    def render(self, frame: FrameState, weather: str | None = None) -> np.ndarray:
        return self.view.render(frame, weather)
