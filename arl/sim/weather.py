"""The six NoCrash weathers as lighting and atmosphere parameters.

A weather is a handful of numbers (sun, ambient and direct light, sky, haze, wetness,
rain) that the renderer turns into per-camera look-up tables once; nothing here is
random, so a weather looks the same in every run. Rain streaks animate with the frame
time through a seeded choice among precomputed overlays (see arl.sim.render.rain).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from arl.sim.scene import WEATHERS


@dataclass(frozen=True)
class Weather:
    name: str
    sun_elevation: float  # rad
    sun_azimuth: float  # rad, world frame (counter-clockwise from +x)
    light: tuple  # RGB tint of all light, 1 = white
    ambient: float  # share of light from the sky dome
    direct: float  # share from the sun, scaled by the surface's facing
    sky_zenith: tuple
    sky_horizon: tuple
    haze: tuple  # colour objects fade to with distance
    visibility: float  # metres at which contrast falls to 1/e
    wetness: float  # 0..1: darker, glossier ground that mirrors the sky
    puddles: float  # 0..1: how strongly puddle cells mirror the sky
    rain: float  # 0..1: density of rain streaks

    def sun_vector(self) -> np.ndarray:
        ce = np.cos(self.sun_elevation)
        return np.array([ce * np.cos(self.sun_azimuth), ce * np.sin(self.sun_azimuth),
                         np.sin(self.sun_elevation)])


_NOON, _SUNSET = np.radians(62.0), np.radians(9.0)
_WEST = np.radians(200.0)

_TABLE = {
    "clear_noon": Weather("clear_noon", _NOON, np.radians(140.0), (1.0, 1.0, 0.98), 0.55, 0.55,
                          (70, 130, 220), (178, 206, 236), (190, 210, 232), 900.0, 0.0, 0.0, 0.0),
    "wet_noon": Weather("wet_noon", _NOON, np.radians(140.0), (0.92, 0.94, 0.98), 0.6, 0.35,
                        (112, 138, 170), (186, 196, 206), (180, 188, 196), 500.0, 0.7, 0.6, 0.0),
    "hard_rain_noon": Weather("hard_rain_noon", _NOON, np.radians(140.0), (0.72, 0.75, 0.8), 0.7,
                              0.1, (96, 102, 112), (150, 156, 162), (140, 146, 152), 110.0, 1.0,
                              0.9, 1.0),
    "clear_sunset": Weather("clear_sunset", _SUNSET, _WEST, (1.0, 0.8, 0.62), 0.62, 0.6,
                            (60, 84, 150), (250, 170, 100), (226, 164, 124), 600.0, 0.0, 0.0, 0.0),
    "wet_sunset": Weather("wet_sunset", _SUNSET, _WEST, (0.92, 0.76, 0.62), 0.64, 0.4,
                          (70, 80, 120), (220, 150, 110), (196, 150, 126), 400.0, 0.75, 0.7, 0.0),
    "soft_rain_sunset": Weather("soft_rain_sunset", _SUNSET, _WEST, (0.86, 0.72, 0.62), 0.7, 0.2,
                                (84, 86, 108), (190, 146, 120), (170, 140, 124), 220.0, 0.8, 0.7,
                                0.35),
}
assert tuple(_TABLE) == WEATHERS


def get_weather(name: str) -> Weather:
    try:
        return _TABLE[name]
    except KeyError:
        raise KeyError(f"unknown weather '{name}'; known: {', '.join(WEATHERS)}") from None
