"""A position trajectory with the tool's orientation: the [trajectory.orientation] rotations, ω_d
and ω̇_d against finite differences of R_d, and the samples in arrays equal to one by one."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pinforce
from helpers import ulps
from pinforce.schema import check_table
from pinforce.world.trajectories import Circle3D
from pinforce.world.trajectories.oriented import KEYS, Oriented, orientation_of, rotation

H = 1e-6


def _turning() -> Oriented:
    circle = Circle3D([0.45, 0.1, 0.2], [0, 0, 1], 0.15, duration=2.0, time_law="quintic")
    table = {"tilt_deg": 5.0, "turn": True, "end_tilt_deg": 20.0, "end_yaw_deg": 90.0}
    params = check_table(KEYS, table, "trajectory.orientation")
    return Oriented(circle, orientation_of(params, circle))


def test_the_tool_points_down_tilted_about_its_axis_and_turned_by_its_yaw() -> None:
    R = rotation(20.0, [0.0, 1.0, 0.0], 30.0)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.degrees(np.arccos(-R[2, 2])) == pytest.approx(20.0)  # the z axis, 20° off world −z
    np.testing.assert_allclose(
        rotation(0.0, [1.0, 0.0, 0.0], 0.0), np.diag([1.0, -1.0, -1.0]), atol=ulps(1.0)
    )
    yawed = rotation(0.0, [1.0, 0.0, 0.0], 90.0)
    np.testing.assert_allclose(yawed[:, 0], [0.0, 1.0, 0.0], atol=ulps(1.0))  # the tool's x along world y
    with pytest.raises(pinforce.PinforceError, match="horizontal"):
        rotation(10.0, [0.0, 0.0, 1.0], 0.0)


def test_omega_d_and_its_rate_are_the_derivatives_of_r_d() -> None:
    """[ω_d]× = Ṙ_d R_dᵀ: ω_d = log(R_d(t + h) R_d(t − h)ᵀ) / 2h, and ω̇_d its central difference."""
    trajectory = _turning()
    for t in np.linspace(0.05, 1.95, 9):
        ref, plus, minus = (trajectory.sample(t + s) for s in (0.0, H, -H))
        omega = pin.log3(plus.R_d @ minus.R_d.T) / (2 * H)
        np.testing.assert_allclose(ref.omega_d, omega, rtol=0.0, atol=1e-7)
        np.testing.assert_allclose(ref.omega_d_dot, (plus.omega_d - minus.omega_d) / (2 * H), atol=1e-6)


def test_it_turns_from_the_start_to_the_end_orientation_and_holds() -> None:
    trajectory = _turning()
    np.testing.assert_allclose(trajectory.sample(0.0).R_d, rotation(5.0, [1, 0, 0], 0.0), atol=1e-12)
    for t in (2.0, 3.0):
        np.testing.assert_allclose(trajectory.sample(t).R_d, rotation(20.0, [1, 0, 0], 90.0), atol=1e-12)
        np.testing.assert_array_equal(trajectory.sample(t).omega_d, np.zeros(3))


def test_samples_in_arrays_are_the_samples_one_by_one() -> None:
    trajectory = _turning()
    times = np.array([-0.1, 0.0, 0.37, 1.0, 1.9, 2.0, 2.5])
    many = trajectory.sample_many(times)
    assert many.R_d is not None and many.R_d.shape == (len(times), 3, 3) and not many.R_d.flags.writeable
    for k, t in enumerate(times):
        for got, expected in zip(many.at(k), trajectory.sample(float(t)), strict=True):
            np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-13)


def test_it_keeps_the_position_trajectorys_geometry() -> None:
    trajectory = _turning()
    circle = trajectory.position
    assert trajectory.p == 3 and trajectory.duration == circle.duration
    assert trajectory.plane() == circle.plane() and trajectory.circle() is not None
    np.testing.assert_array_equal(trajectory.sample(0.7).Xd, circle.sample(0.7).Xd)


@pytest.mark.parametrize("axis", ["z", "-z", "x", "-x", "y", "-y"])
def test_the_tool_axis_is_the_frames_axis_that_points_down(axis: str) -> None:
    local = np.zeros(3)
    local["xyz".index(axis[-1])] = -1.0 if axis.startswith("-") else 1.0
    for tilt, yaw in ((0.0, 0.0), (20.0, 35.0)):
        R = rotation(tilt, [0.0, 1.0, 0.0], yaw, axis)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        assert np.degrees(np.arccos(-(R @ local)[2])) == pytest.approx(tilt)
