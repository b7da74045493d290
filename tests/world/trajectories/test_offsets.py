"""Trajectories pressed into a surface: Shifted (a plane wall) and RadialOffset (a round wall)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pinforce
from helpers import ulps
from pinforce.world.trajectories import Circle3D, CircleArc, RadialOffset, Segment, Shifted

H = 1e-6


def _assert_derivatives_match_finite_differences(trajectory: pinforce.Trajectory) -> None:
    """Ẋd against the central difference of Xd, Ẍd against that of Ẋd, inside (0, duration)."""
    T = trajectory.duration
    for t in np.linspace(0.01 * T, 0.99 * T, 23):
        ref = trajectory.sample(t)
        plus, minus = trajectory.sample(t + H), trajectory.sample(t - H)
        np.testing.assert_allclose(ref.Xd_dot, (plus.Xd - minus.Xd) / (2 * H), rtol=0.0, atol=1e-7)
        np.testing.assert_allclose(ref.Xd_ddot, (plus.Xd_dot - minus.Xd_dot) / (2 * H), rtol=0.0, atol=1e-6)


def _close(a: np.ndarray, b: np.ndarray) -> None:
    np.testing.assert_allclose(a, b, rtol=0.0, atol=ulps(b, 1.0, n=4.5))  # 1e-15 of max(1, |b|)


@pytest.mark.parametrize(
    ("inner", "center", "depth"),
    [
        # A circle about another point: the offset direction turns at a varying rate.
        (
            CircleArc(center=[0.1, -0.2], radius=0.5, start_angle=0.3, sweep=2.0, duration=0.8),
            [0.0, 0.0],
            0.05,
        ),
        (
            CircleArc(center=[0.3, 0.1], radius=0.2, start_angle=-1.0, sweep=4.0, duration=1.2),
            [0.1, 0.0],
            -0.02,
        ),
        (Segment([0.1, 0.2], [0.5, -0.1], 1.5), [0.0, 0.0], 0.05),
        (Segment([0.1, 0.2, 0.3], [0.4, -0.1, 0.2], 1.5), [0.2, 0.3, -0.1], 0.04),
    ],
)
def test_radial_offset_derivatives_match_finite_differences(inner, center, depth: float) -> None:
    offset = RadialOffset(inner, np.array(center), depth)
    assert offset.p == inner.p and offset.duration == inner.duration
    _assert_derivatives_match_finite_differences(offset)
    for t in np.linspace(0.0, inner.duration, 9):  # Xd' = Xd + δ (Xd − c)/|Xd − c|
        Xd, moved = inner.sample(t).Xd, offset.sample(t).Xd
        distance = np.linalg.norm(Xd - center)
        assert np.linalg.norm(moved - center) == pytest.approx(distance + depth, rel=1e-14)
        np.testing.assert_allclose(moved - Xd, depth * (Xd - center) / distance, rtol=0.0, atol=ulps(Xd))


@pytest.mark.parametrize("depth", [0.03, -0.1, 0.0])
def test_a_circle_about_the_centre_becomes_the_circle_of_radius_r_plus_depth(depth: float) -> None:
    kwargs = dict(center=[0.1, -0.2], start_angle=0.3, sweep=2.0, duration=0.8)
    offset = RadialOffset(CircleArc(radius=0.5, **kwargs), np.array([0.1, -0.2]), depth)
    bigger = CircleArc(radius=0.5 + depth, **kwargs)
    for t in np.linspace(-0.1, 0.9, 101):
        for a, b in zip(offset.sample(t)[:3], bigger.sample(t)[:3], strict=True):
            _close(a, b)
    center, radius = offset.circle()
    np.testing.assert_array_equal(center, [0.1, -0.2])
    assert radius == 0.5 + depth


def test_radial_offset_of_a_3d_circle_about_its_centre_stays_in_its_plane() -> None:
    circle = Circle3D([0.4, 0.1, 0.2], [0.3, -0.5, 0.8], 0.15, start_angle=0.3, duration=2.0)
    offset = RadialOffset(circle, circle.center, 0.02)
    bigger = Circle3D([0.4, 0.1, 0.2], [0.3, -0.5, 0.8], 0.17, start_angle=0.3, duration=2.0)
    for t in np.linspace(0.0, 2.0, 41):
        for a, b in zip(offset.sample(t)[:3], bigger.sample(t)[:3], strict=True):
            _close(a, b)
    assert offset.circle()[1] == pytest.approx(0.17, abs=ulps(0.17, n=1))


def test_radial_offset_answers_a_circle_only_about_its_centre() -> None:
    circle = CircleArc(center=[0.1, -0.2], radius=0.5)
    assert RadialOffset(circle, np.array([0.0, 0.0]), 0.05).circle() is None
    assert RadialOffset(Segment([0.1, 0.2], [0.5, -0.1], 1.0), np.zeros(2), 0.05).circle() is None
    assert RadialOffset(circle, np.array([0.1, -0.2]), 0.05).plane() is None  # p = 2: no plane of R³


@pytest.mark.parametrize(
    "inner",
    [
        CircleArc(center=[0.1, -0.2], radius=0.5, start_angle=0.3, sweep=2.0, duration=0.8),
        Segment([0.1, 0.2, 0.3], [0.4, -0.1, 0.2], 1.5),
        Circle3D([0.4, 0.1, 0.2], [0.0, 1.0, 1.0], 0.12, start_angle=1.0, sweep=math.pi, duration=1.5),
    ],
)
def test_shifted_adds_the_offset_and_keeps_the_derivatives(inner: pinforce.Trajectory) -> None:
    offset = np.arange(1, inner.p + 1) * -0.01
    shifted = Shifted(inner, offset)
    assert shifted.p == inner.p and shifted.duration == inner.duration
    for t in np.linspace(-0.1, inner.duration + 0.1, 31):
        a, b = shifted.sample(t), inner.sample(t)
        np.testing.assert_array_equal(a.Xd, b.Xd + offset)
        np.testing.assert_array_equal(a.Xd_dot, b.Xd_dot)
        np.testing.assert_array_equal(a.Xd_ddot, b.Xd_ddot)
    _assert_derivatives_match_finite_differences(shifted)


def test_shifted_keeps_the_offset_it_was_given() -> None:
    offset = np.array([0.0, -0.01])
    shifted = Shifted(CircleArc(), offset)
    offset[1] = 5.0  # the caller's array changes afterwards
    np.testing.assert_array_equal(shifted.sample(0.0).Xd, [0.76, -0.01])


def test_shifted_moves_the_circle_and_the_plane_the_path_lies_on() -> None:
    circle = CircleArc(center=[0.1, -0.2], radius=0.5)
    center, radius = Shifted(circle, np.array([0.0, 0.3])).circle()
    np.testing.assert_allclose(center, [0.1, 0.1], rtol=0.0, atol=ulps(circle.center, 0.3, n=1))
    assert radius == 0.5
    assert Shifted(circle, np.array([0.0, 0.3])).plane() is None
    assert Shifted(Segment([0, 0, 0], [1, 0, 0], 1.0), np.ones(3)).circle() is None
    assert Shifted(Segment([0, 0, 0], [1, 0, 0], 1.0), np.ones(3)).plane() is None
    disc = Circle3D([0.4, 0.1, 0.2], [0.0, 0.0, 1.0], 0.15)
    plane = Shifted(disc, np.array([0.0, 0.0, -0.005])).plane()
    np.testing.assert_allclose(plane.origin, [0.4, 0.1, 0.195], rtol=0.0, atol=ulps(disc.center, n=1))
    for a, b in zip(plane[1:], disc.plane()[1:], strict=True):  # the frame (u, w, n) is unchanged
        np.testing.assert_array_equal(a, b)
    center3, radius3 = Shifted(disc, np.array([0.0, 0.0, -0.005])).circle()
    np.testing.assert_allclose(center3, [0.4, 0.1, 0.195], rtol=0.0, atol=ulps(disc.center, n=1))
    assert radius3 == 0.15
