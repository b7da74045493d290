"""The 3-D circle: its plane's frame, geometry, the paper's time law, derivatives."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PLANAR3, ulps
from pinforce.schema import check_table
from pinforce.world.trajectories import Circle3D, plane_basis


@pytest.mark.parametrize("normal", [[0, 0, 1], [1, 0, 0], [0.3, -0.5, 0.8], [0, 1e-3, -1]])
def test_plane_basis_is_right_handed_and_orthonormal(normal) -> None:
    u, w, n = plane_basis(normal)
    np.testing.assert_allclose(np.stack([u, w, n]) @ np.stack([u, w, n]).T, np.eye(3), atol=ulps(1.0, n=64))
    np.testing.assert_allclose(np.cross(u, w), n, atol=ulps(1.0, n=64))
    np.testing.assert_allclose(n, np.array(normal) / np.linalg.norm(normal))


def test_horizontal_plane_uses_x_and_y() -> None:
    u, w, _ = plane_basis([0, 0, 2.0])
    np.testing.assert_allclose(u, [1, 0, 0])
    np.testing.assert_allclose(w, [0, 1, 0])


def test_circle_lies_in_its_plane_at_its_radius() -> None:
    c = Circle3D([0.4, 0.1, 0.2], [0.3, -0.5, 0.8], 0.15, start_angle=0.3, sweep=2 * math.pi, duration=2.0)
    for t in np.linspace(0.0, 2.0, 41):
        Xd = c.sample(t).Xd
        assert abs((Xd - c.center) @ c.normal) <= ulps(Xd, c.center, n=64)
        assert np.linalg.norm(Xd - c.center) == pytest.approx(0.15, abs=ulps(Xd, c.center, n=64))
    np.testing.assert_allclose(
        c.sample(0.0).Xd, c.sample(2.0).Xd, atol=ulps(c.center, n=64)
    )  # a full circle closes
    assert not c.sample(0.0).Xd_dot.any() and not c.sample(2.0).Xd_dot.any()  # rest to rest


def test_derivatives_match_finite_differences() -> None:
    trajectory = Circle3D(
        [0.4, 0.1, 0.2], [0.0, 1.0, 1.0], 0.12, start_angle=1.0, sweep=math.pi, duration=1.5
    )
    h = 1e-6
    for t in np.linspace(0.05, 1.45, 15):
        ref = trajectory.sample(t)
        plus, minus = trajectory.sample(t + h), trajectory.sample(t - h)
        np.testing.assert_allclose(ref.Xd_dot, (plus.Xd - minus.Xd) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(ref.Xd_ddot, (plus.Xd_dot - minus.Xd_dot) / (2 * h), atol=1e-6)


def test_it_answers_its_circle_its_plane_and_in_plane_coordinates() -> None:
    c = Circle3D([0.4, 0.1, 0.2], [0.3, -0.5, 0.8], 0.15, start_angle=0.3, duration=2.0)
    center, radius = c.circle()
    np.testing.assert_array_equal(center, [0.4, 0.1, 0.2])
    assert radius == 0.15
    plane = c.plane()
    np.testing.assert_array_equal(plane.origin, c.center)
    for a, b in zip(plane[1:], plane_basis([0.3, -0.5, 0.8]), strict=True):
        np.testing.assert_array_equal(a, b)
    points = np.array([c.sample(t).Xd for t in np.linspace(0.0, 2.0, 11)])
    uv = c.in_plane(points)
    np.testing.assert_allclose(np.linalg.norm(uv, axis=1), 0.15, rtol=0.0, atol=ulps(0.15))
    np.testing.assert_allclose(uv[0], 0.15 * np.array([math.cos(0.3), math.sin(0.3)]), atol=ulps(0.15))


def test_from_params_takes_degrees_and_needs_three_axes(robot) -> None:
    table = {"center": [0.4, 0.1, 0.2], "radius": 0.15, "start_angle_deg": 90.0, "sweep_deg": 180.0}
    params = check_table(Circle3D.KEYS, table, "trajectory")
    flat = pinforce.Robot.from_urdf(PLANAR3, "tip", "xyz")
    c = Circle3D.from_params(params, pinforce.TrajectoryContext(flat, Path(".")))
    assert (c.start_angle, c.sweep, c.duration) == (math.pi / 2, math.pi, 1.0)
    np.testing.assert_array_equal(c.normal, [0.0, 0.0, 1.0])  # the default normal
    with pytest.raises(pinforce.PinforceError, match=r"needs a 3-axis task space.*'xz'; use type = 'circle'"):
        Circle3D.from_params(params, pinforce.TrajectoryContext(robot, Path(".")))


@pytest.mark.parametrize(
    "make, pattern",
    [
        (lambda: Circle3D([0, 0], [0, 0, 1], 0.1), "3 coordinates"),
        (lambda: Circle3D([0, 0, 0], [0, 0, 0], 0.1), "non-zero"),
        (lambda: Circle3D([0, 0, 0], [0, 0, 1], -0.1), "radius must be positive"),
        (lambda: Circle3D([0, 0, 0], [0, 0, 1], 0.1, duration=0.0), "duration must be positive"),
    ],
)
def test_bad_circles_are_refused(make, pattern: str) -> None:
    with pytest.raises(pinforce.PinforceError, match=pattern):
        make()
