"""The paper's circle: its time law, and analytic derivatives against finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pinforce
from pinforce.trajectory import paper_time_law


def test_time_law_is_the_papers_and_rest_to_rest() -> None:
    for t in np.linspace(0.0, 1.0, 11):
        s, _, _ = paper_time_law(t, 1.0, math.pi)
        assert s == pytest.approx(3 * math.pi * t**2 - 2 * math.pi * t**3, abs=1e-15)
    assert paper_time_law(0.0, 1.0, math.pi)[:2] == (0.0, 0.0)
    assert paper_time_law(1.0, 1.0, math.pi)[:2] == (math.pi, 0.0)
    assert paper_time_law(1.7, 1.0, math.pi) == (math.pi, 0.0, 0.0)


def test_circle_positions_are_the_papers() -> None:
    circle = pinforce.CircleArc()
    for t in np.linspace(0.0, 1.0, 7):
        s = 3 * math.pi * t**2 - 2 * math.pi * t**3
        np.testing.assert_allclose(circle.sample(t).Xd, [0.76 * math.cos(s), 0.76 * math.sin(s)], atol=1e-15)
    np.testing.assert_allclose(circle.sample(1.3).Xd, [-0.76, 0.0], atol=1e-15)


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


def test_fixed_point_has_zero_derivatives() -> None:
    ref = pinforce.FixedPoint([0.5, 0.2]).sample(3.0)
    np.testing.assert_array_equal(ref.Xd, [0.5, 0.2])
    assert not ref.Xd_dot.any() and not ref.Xd_ddot.any()
