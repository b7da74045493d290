"""What the trajectories share: the paper's time law, and the answers of a trajectory that lies on nothing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import pinforce
from pinforce.world.trajectories.base import check_circle, check_dimension, paper_time_law


def test_time_law_is_the_papers_and_rest_to_rest() -> None:
    for t in np.linspace(0.0, 1.0, 11):
        s, _, _ = paper_time_law(t, 1.0, math.pi)
        assert s == pytest.approx(3 * math.pi * t**2 - 2 * math.pi * t**3, abs=1e-15)
    assert paper_time_law(0.0, 1.0, math.pi)[:2] == (0.0, 0.0)
    assert paper_time_law(1.0, 1.0, math.pi)[:2] == (math.pi, 0.0)
    assert paper_time_law(1.7, 1.0, math.pi) == (math.pi, 0.0, 0.0)
    assert paper_time_law(-0.5, 1.0, math.pi) == (0.0, 0.0, 0.0)


def test_time_law_derivatives_match_finite_differences() -> None:
    h = 1e-6
    for t in np.linspace(0.01, 1.99, 21):
        _, s_dot, s_ddot = paper_time_law(t, 2.0, 3.0)
        plus, minus = paper_time_law(t + h, 2.0, 3.0), paper_time_law(t - h, 2.0, 3.0)
        assert s_dot == pytest.approx((plus[0] - minus[0]) / (2 * h), abs=1e-8)
        assert s_ddot == pytest.approx((plus[1] - minus[1]) / (2 * h), abs=1e-8)


def test_a_trajectory_lies_on_no_circle_and_in_no_plane_unless_it_says_so() -> None:
    point = pinforce.FixedPoint([0.5, 0.2, 0.1])
    assert point.circle() is None and point.plane() is None


def test_checks_name_the_problem(robot) -> None:
    with pytest.raises(pinforce.PinforceError, match="circle radius must be positive, got 0"):
        check_circle(0.0, 1.0)
    with pytest.raises(pinforce.PinforceError, match="duration must be positive, got -1"):
        check_circle(0.5, -1.0)
    with pytest.raises(
        pinforce.PinforceError, match=r"a disc trajectory needs a 3-axis task space.*'xz'; hint"
    ):
        check_dimension("disc", 3, pinforce.TrajectoryContext(robot, Path(".")), "; hint")
    check_dimension("disc", 2, pinforce.TrajectoryContext(robot, Path(".")))  # no error
