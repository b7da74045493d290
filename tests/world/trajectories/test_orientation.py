"""Desired orientations: held, or turned by slerp along the time law, with consistent ω_d and ω̇_d."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from helpers import ulps
from pinforce.robot.orientation import angle, tool_down
from pinforce.world.trajectories.base import quintic_time_law
from pinforce.world.trajectories.orientation import Slerp


@pytest.mark.parametrize("time_law", [None, quintic_time_law], ids=["cubic", "quintic"])
def test_a_turn_goes_from_r0_to_r1_with_the_velocity_and_acceleration_it_reports(time_law) -> None:
    R0, R1 = tool_down(), tool_down(20.0, (0.0, 1.0, 0.0)) @ pin.exp3(np.array([0.0, 0.0, 0.6]))
    turn = Slerp(R0, R1, 2.0) if time_law is None else Slerp(R0, R1, 2.0, time_law)
    np.testing.assert_allclose(turn.sample(0.0).R_d, R0, atol=1e-12)
    np.testing.assert_allclose(turn.sample(2.0).R_d, R1, atol=1e-12)
    np.testing.assert_allclose(turn.sample(3.0).omega_d, 0.0)
    h = 1e-6
    for t in (0.3, 1.0, 1.7):
        now = turn.sample(t)
        before, after = turn.sample(t - h), turn.sample(t + h)
        omega_fd = pin.log3(after.R_d @ before.R_d.T) / (2 * h)  # Ṙ = [ω]× R, world frame
        np.testing.assert_allclose(now.omega_d, omega_fd, atol=1e-7)
        np.testing.assert_allclose(now.omega_d_dot, (after.omega_d - before.omega_d) / (2 * h), atol=1e-6)
    assert angle(turn.sample(1.0).R_d, R0) == pytest.approx(0.5 * angle(R1, R0), rel=1e-9)  # s(T/2) = 1/2


def test_without_a_second_orientation_it_holds_still() -> None:
    held = Slerp(tool_down(15.0))
    for t in (0.0, 0.5, 2.0):
        sample = held.sample(t)
        np.testing.assert_allclose(sample.R_d, tool_down(15.0), atol=ulps(1.0))
        np.testing.assert_allclose(sample.omega_d, 0.0, atol=ulps(1.0))


def test_a_matrix_that_is_not_a_rotation_is_refused() -> None:
    with pytest.raises(ValueError, match="rotation matrix"):
        Slerp(np.diag([1.0, 1.0, -1.0]))
