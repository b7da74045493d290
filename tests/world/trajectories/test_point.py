"""A fixed target: regulation, Ẋd = Ẍd = 0."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinforce
from pinforce.schema import check_table


def test_fixed_point_has_zero_derivatives() -> None:
    ref = pinforce.FixedPoint([0.5, 0.2]).sample(3.0)
    np.testing.assert_array_equal(ref.Xd, [0.5, 0.2])
    assert not ref.Xd_dot.any() and not ref.Xd_ddot.any()


def test_it_is_held_at_every_time_and_keeps_its_own_copy() -> None:
    given = np.array([0.5, 0.2, -0.1])
    point = pinforce.FixedPoint(given)
    given[0] = 9.0
    assert point.p == 3
    for t in (-1.0, 0.0, 0.7, 100.0):
        np.testing.assert_array_equal(point.sample(t).Xd, [0.5, 0.2, -0.1])


def test_from_params_checks_the_dimension(robot) -> None:
    context = pinforce.TrajectoryContext(robot, Path("."))
    point = pinforce.FixedPoint.from_params(
        check_table(pinforce.FixedPoint.KEYS, {"position": [0.6, 0.1]}, "trajectory"), context
    )
    np.testing.assert_array_equal(point.sample(0.0).Xd, [0.6, 0.1])
    with pytest.raises(
        pinforce.PinforceError, match=r"trajectory.position has 3 coordinates.*'xz' has p = 2"
    ):
        pinforce.FixedPoint.from_params(
            check_table(pinforce.FixedPoint.KEYS, {"position": [0.6, 0.1, 0.0]}, "trajectory"), context
        )
    with pytest.raises(pinforce.ScenarioError, match=r"missing key 'trajectory.position'"):
        check_table(pinforce.FixedPoint.KEYS, {}, "trajectory")


@pytest.mark.parametrize("Xd", [[], [[0.1, 0.2]], 0.3])
def test_a_target_must_be_a_point(Xd) -> None:
    with pytest.raises(pinforce.PinforceError, match="must be a point"):
        pinforce.FixedPoint(Xd)
