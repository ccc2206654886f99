"""The camera model against the reference camera's numbers."""

import numpy as np
import pytest

from arl.sim.render.rig import CameraRig, CameraSpec


def test_effective_intrinsics_of_the_cropped_reference_camera():
    fx, fy, cx, cy = CameraSpec().intrinsics
    f = 400 / np.tan(np.radians(50))  # 800 px over 100 deg
    assert fx == pytest.approx(f / 4)  # 800 -> 200 columns
    assert fy == pytest.approx(f * 88 / 395)  # rows 65..460 -> 88 rows
    assert cx == pytest.approx(100)
    assert cy == pytest.approx((300 - 65) * 88 / 395)


def test_horizon_row_follows_the_pitch():
    rig = CameraRig(CameraSpec())
    slope = rig.slope.reshape(88, 200)[:, 100]
    horizon = np.nonzero(slope < 0)[0][0]  # first row looking down
    expected = CameraSpec().intrinsics[3] - CameraSpec().intrinsics[1] * np.tan(np.radians(15))
    assert abs(horizon - expected) < 1.0  # ~row 32 of 88


def test_bottom_row_sees_the_ground_just_ahead_of_the_bonnet():
    rig = CameraRig(CameraSpec())
    bottom_centre = 87 * 200 + 100
    k = np.searchsorted(rig.ground_pix, bottom_centre)
    fx, fy, cx, cy = CameraSpec().intrinsics
    below = np.radians(15) + np.arctan((87.5 - cy) / fy)
    assert rig.ground_x[k] == pytest.approx(2.0 + 1.4 / np.tan(below), rel=1e-3)
    assert abs(rig.ground_y[k]) < 0.05


@pytest.mark.parametrize("yaw", [-30.0, 0.0, 30.0])
def test_lateral_cameras_look_sideways_and_project_back(yaw):
    rig = CameraRig(CameraSpec(yaw_deg=yaw))
    horizon_centre = 31 * 200 + 100
    assert np.degrees(rig.azimuth[horizon_centre]) == pytest.approx(-yaw, abs=0.5)  # yaw > 0: right
    sel = rig.ground_pix[::997]
    k = np.searchsorted(rig.ground_pix, sel)
    pts = np.stack([rig.ground_x[k], rig.ground_y[k], np.zeros(len(k))], 1)
    rc = rig.project(pts)
    assert np.allclose(rc[:, 0], sel // 200, atol=1e-3)
    assert np.allclose(rc[:, 1], sel % 200, atol=1e-3)
