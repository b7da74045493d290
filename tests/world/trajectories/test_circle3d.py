"""The 3-D circle and the segment: geometry, the paper's time law, derivatives."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pinforce
from pinforce.trajectory_3d import Circle3D, Segment, plane_basis


@pytest.mark.parametrize("normal", [[0, 0, 1], [1, 0, 0], [0.3, -0.5, 0.8], [0, 1e-3, -1]])
def test_plane_basis_is_right_handed_and_orthonormal(normal) -> None:
    u, w, n = plane_basis(normal)
    np.testing.assert_allclose(np.stack([u, w, n]) @ np.stack([u, w, n]).T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(np.cross(u, w), n, atol=1e-14)
    np.testing.assert_allclose(n, np.array(normal) / np.linalg.norm(normal))


def test_horizontal_plane_uses_x_and_y() -> None:
    u, w, _ = plane_basis([0, 0, 2.0])
    np.testing.assert_allclose(u, [1, 0, 0])
    np.testing.assert_allclose(w, [0, 1, 0])


def test_circle_lies_in_its_plane_at_its_radius() -> None:
    c = Circle3D([0.4, 0.1, 0.2], [0.3, -0.5, 0.8], 0.15, start_angle=0.3, sweep=2 * math.pi, duration=2.0)
    for t in np.linspace(0.0, 2.0, 41):
        Xd = c.sample(t).Xd
        assert abs((Xd - c.center) @ c.normal) < 1e-14
        assert np.linalg.norm(Xd - c.center) == pytest.approx(0.15, abs=1e-14)
    np.testing.assert_allclose(c.sample(0.0).Xd, c.sample(2.0).Xd, atol=1e-14)  # a full circle closes
    assert not c.sample(0.0).Xd_dot.any() and not c.sample(2.0).Xd_dot.any()  # rest to rest


@pytest.mark.parametrize(
    "trajectory",
    [
        Circle3D([0.4, 0.1, 0.2], [0.0, 1.0, 1.0], 0.12, start_angle=1.0, sweep=math.pi, duration=1.5),
        Segment([0.1, 0.2, 0.3], [0.4, -0.1, 0.2], 1.5),
        Segment([0.0, 0.2], [0.3, 0.2], 1.5),
    ],
)
def test_derivatives_match_finite_differences(trajectory: pinforce.Trajectory) -> None:
    h = 1e-6
    for t in np.linspace(0.05, 1.45, 15):
        ref = trajectory.sample(t)
        plus, minus = trajectory.sample(t + h), trajectory.sample(t - h)
        np.testing.assert_allclose(ref.Xd_dot, (plus.Xd - minus.Xd) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(ref.Xd_ddot, (plus.Xd_dot - minus.Xd_dot) / (2 * h), atol=1e-6)


def test_segment_goes_from_start_to_end_with_the_paper_time_law() -> None:
    seg = Segment([0.0, 0.0, 0.0], [0.3, 0.0, 0.0], 2.0)
    np.testing.assert_allclose(seg.sample(0.0).Xd, [0, 0, 0])
    np.testing.assert_allclose(seg.sample(1.0).Xd, [0.15, 0, 0])  # s(½) = ½
    np.testing.assert_allclose(seg.sample(5.0).Xd, [0.3, 0, 0])
    # Peak speed of 3τ² − 2τ³ is 1.5 / T times the length, at mid-time.
    assert seg.sample(1.0).Xd_dot[0] == pytest.approx(0.3 * 1.5 / 2.0)


@pytest.mark.parametrize(
    "make, pattern",
    [
        (lambda: Circle3D([0, 0], [0, 0, 1], 0.1), "3 coordinates"),
        (lambda: Circle3D([0, 0, 0], [0, 0, 0], 0.1), "non-zero"),
        (lambda: Circle3D([0, 0, 0], [0, 0, 1], -0.1), "radius must be positive"),
        (lambda: Segment([0, 0, 0], [1, 1], 1.0), "same dimension"),
        (lambda: Segment([0, 0], [1, 1], 0.0), "duration must be positive"),
    ],
)
def test_bad_trajectories_are_refused(make, pattern: str) -> None:
    with pytest.raises(pinforce.PinforceError, match=pattern):
        make()
