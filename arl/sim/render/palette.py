"""The look of each town style: material, building and street-furniture colours.

Styles differ enough (asphalt tone, sidewalk and grass hue, facades) that a model can
tell the towns apart, as CARLA's Town01 and Town02 differ. A town plugin brings its own
look as a ``Palette`` in its spec's ``style``; an unknown style name falls back to a
stable pick so that such a town still renders (and always the same way).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace

import numpy as np

from arl.config import ConfigError
from arl.sim.scene import MATERIALS


@dataclass(frozen=True)
class Palette:
    """Colours of a town's look (RGB tuples; hashable, so a TownSpec can hold one)."""

    ground: tuple  # one RGB per material of arl.sim.scene.MATERIALS
    buildings: tuple  # facade RGBs, indexed by StaticScene.building_style (modulo)
    window: tuple = (70, 86, 104)
    roof: tuple = (96, 90, 86)
    pole: tuple = (92, 94, 96)
    housing: tuple = (38, 40, 38)
    bev_building: tuple = (70, 70, 78)

    def ground_rgb(self) -> np.ndarray:
        return np.asarray(self.ground, np.float32)

    def building_rgb(self) -> np.ndarray:
        return np.asarray(self.buildings, np.float32)


PALETTES = {
    # grass, road, lane marking, kerb, sidewalk, crosswalk, stop line
    "town01": Palette(
        ground=((86, 122, 62), (118, 116, 114), (226, 222, 200), (168, 164, 156),
                (176, 164, 140), (224, 224, 220), (234, 234, 230)),
        buildings=((150, 88, 70), (186, 164, 128), (120, 110, 100), (170, 120, 92),
                   (200, 190, 170), (132, 72, 60)),
    ),
    "town02": Palette(
        ground=((116, 132, 70), (84, 84, 90), (232, 208, 96), (150, 150, 150),
                (152, 120, 112), (230, 230, 230), (240, 240, 240)),
        buildings=((210, 206, 196), (150, 166, 182), (228, 200, 150), (180, 180, 190),
                   (110, 130, 150), (236, 226, 214)),
        window=(56, 70, 92), roof=(70, 70, 76),
    ),
}


BUILDING_FIELDS = ("buildings", "window", "roof")
LOOK_PARTS = (*MATERIALS, "buildings")  # what borrowed() can take; "buildings" is BUILDING_FIELDS


def borrowed(palette: Palette, donor: Palette, parts) -> Palette:
    """``palette`` with ``parts`` (ground materials by name, ``buildings``, or ``all``)
    taken from ``donor``: a town painted in part with another's colours tells which part
    of its look a model reads (tools/drive_diagnosis.py --look)."""
    parts = tuple(LOOK_PARTS if tuple(parts) == ("all",) else parts)
    unknown = [p for p in parts if p not in LOOK_PARTS]
    if unknown:
        raise ConfigError(f"look: unknown part '{unknown[0]}'; known: all, {', '.join(LOOK_PARTS)}")
    ground = tuple(donor.ground[i] if m in parts else palette.ground[i] for i, m in enumerate(MATERIALS))
    fields = {f: getattr(donor, f) for f in BUILDING_FIELDS} if "buildings" in parts else {}
    return replace(palette, ground=ground, **fields)


def palette_for(style: "str | Palette") -> Palette:
    if isinstance(style, Palette):
        return style
    if style in PALETTES:
        return PALETTES[style]
    names = sorted(PALETTES)
    return PALETTES[names[zlib.crc32(style.encode()) % len(names)]]
