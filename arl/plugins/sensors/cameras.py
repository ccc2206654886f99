"""The three RGB cameras of the paper's data collection, as ``arl.sensors`` plugins
(the camera itself is :class:`arl.sim.camera.Camera`).

Their crop, size, field of view, mount and yaws are the reference's, as
docs/conventions.md lists them.
"""

from __future__ import annotations

from arl.sim.camera import Camera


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
