"""Town looks: a palette borrows parts of another's (what tools/drive_diagnosis.py --look paints)."""

import pytest

from arl.config import ConfigError
from arl.sim.render.palette import BUILDING_FIELDS, PALETTES, borrowed
from arl.sim.scene import MATERIALS

T1, T2 = PALETTES["town01"], PALETTES["town02"]


def test_a_borrowed_material_is_the_donors_and_the_rest_stays():
    road = MATERIALS.index("road")
    mixed = borrowed(T2, T1, ["road"])
    assert mixed.ground[road] == T1.ground[road] != T2.ground[road]
    assert all(mixed.ground[i] == T2.ground[i] for i in range(len(MATERIALS)) if i != road)
    assert all(getattr(mixed, f) == getattr(T2, f) for f in BUILDING_FIELDS)


def test_buildings_take_facades_windows_and_roofs_and_all_takes_everything():
    mixed = borrowed(T2, T1, ["buildings"])
    assert mixed.ground == T2.ground and all(getattr(mixed, f) == getattr(T1, f) for f in BUILDING_FIELDS)
    assert borrowed(T2, T1, ["all"]) == T1
    assert borrowed(T2, T1, []) == T2


def test_an_unknown_part_is_one_line_naming_it_and_the_known_ones():
    with pytest.raises(ConfigError, match=r"unknown part 'rood'; known: all, grass, road, .*buildings$"):
        borrowed(T2, T1, ["road", "rood"])
