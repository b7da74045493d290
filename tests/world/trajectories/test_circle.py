"""The paper's circle: its positions, analytic derivatives against finite differences, its table."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PLANAR3, ulps
from pinforce.schema import check_table


def test_circle_positions_are_the_papers() -> None:
    circle = pinforce.CircleArc()
    for t in np.linspace(0.0, 1.0, 7):
        s = 3 * math.pi * t**2 - 2 * math.pi * t**3
        np.testing.assert_allclose(
            circle.sample(t).Xd, [0.76 * math.cos(s), 0.76 * math.sin(s)], atol=ulps(0.76)
        )
    np.testing.assert_allclose(circle.sample(1.3).Xd, [-0.76, 0.0], atol=ulps(0.76))


def test_circle_derivatives_match_finite_differences() -> None:
    circle = pinforce.CircleArc(center=[0.1, -0.2], radius=0.5, start_angle=0.3, sweep=2.0, duration=0.8)
    h = 1e-6
    for t in np.linspace(0.01, 0.79, 17):
        ref = circle.sample(t)
        np.testing.assert_allclose(
            ref.Xd_dot, (circle.sample(t + h).Xd - circle.sample(t - h).Xd) / (2 * h), atol=1e-7
        )
        np.testing.assert_allclose(
            ref.Xd_ddot, (circle.sample(t + h).Xd_dot - circle.sample(t - h).Xd_dot) / (2 * h), atol=1e-6
        )
        assert np.linalg.norm(ref.Xd - circle.center) == pytest.approx(0.5)


@pytest.mark.parametrize("kwargs", [dict(radius=0.0), dict(duration=-1.0), dict(center=[0.0, 0.0, 0.0])])
def test_bad_circle_parameters(kwargs: dict) -> None:
    with pytest.raises(pinforce.PinforceError):
        pinforce.CircleArc(**kwargs)


def test_it_lies_on_its_circle_and_in_no_plane_of_r3() -> None:
    circle = pinforce.CircleArc(center=[0.1, -0.2], radius=0.5)
    center, radius = circle.circle()
    np.testing.assert_array_equal(center, [0.1, -0.2])
    assert radius == 0.5 and circle.plane() is None


def test_from_params_takes_degrees_and_needs_two_axes(robot) -> None:
    table = {
        "center": [0.1, 0.0],
        "radius": 0.5,
        "start_angle_deg": 90.0,
        "sweep_deg": -90.0,
        "duration": 2.0,
    }
    params = check_table(pinforce.CircleArc.KEYS, table, "trajectory")
    circle = pinforce.CircleArc.from_params(params, pinforce.TrajectoryContext(robot, Path(".")))
    assert (circle.start_angle, circle.sweep, circle.duration) == (math.pi / 2, -math.pi / 2, 2.0)
    np.testing.assert_allclose(circle.sample(2.0).Xd, [0.6, 0.0], atol=ulps(0.6))
    default = pinforce.CircleArc.from_params(
        check_table(pinforce.CircleArc.KEYS, {}, "trajectory"), pinforce.TrajectoryContext(robot, Path("."))
    )
    for t in np.linspace(0.0, 1.0, 5):  # the defaults are Section 4's circle
        np.testing.assert_array_equal(default.sample(t).Xd, pinforce.CircleArc().sample(t).Xd)
    flat = pinforce.Robot.from_urdf(PLANAR3, "tip", "xyz")
    with pytest.raises(pinforce.PinforceError, match=r"needs a 2-axis task space.*use type = 'circle3d'"):
        pinforce.CircleArc.from_params(params, pinforce.TrajectoryContext(flat, Path(".")))
