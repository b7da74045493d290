"""The unilateral circular wall: its force, its geometry, how it presses the reference, its table."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PLANAR3, ulps
from pinforce.schema import check_table
from pinforce.world.environments import CircularWall
from pinforce.world.trajectories.base import Reference

Z = np.zeros(2)
KE = [[100.0, 10.0], [10.0, 150.0]]


def _wall(damping: float = 0.0) -> pinforce.CircularWall:
    return pinforce.CircularWall([0.0, 0.0], 0.76, [100.0, 100.0], [20.0, 50.0], damping)


def _tilted() -> pinforce.CircularWall:
    """Off-centre, anisotropic, damped, with friction and a pressed reference: every key in use."""
    return CircularWall([0.05, -0.02], 0.7, KE, [20.0, 50.0], 5.0, 0.2, 0.02, 0.03)


def _context(robot, trajectory: pinforce.Trajectory) -> pinforce.EnvironmentContext:
    return pinforce.EnvironmentContext(robot, Path("."), trajectory)


def _on_ring(wall: CircularWall, radii: np.ndarray, angles: np.ndarray) -> np.ndarray:
    return wall.center + np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1)


@pytest.mark.parametrize("angle", np.linspace(0.0, 2.0 * math.pi, 9))
def test_wall_pushes_nothing_without_penetration(angle: float) -> None:
    wall = _wall(damping=50.0)
    n = np.array([math.cos(angle), math.sin(angle)])
    for r in (0.0 + 1e-9, 0.3, 0.7599999):
        F = wall.compute_force(r * n, 3.0 * n, Reference(Z, Z, Z))
        assert not F.any()


@pytest.mark.parametrize("angle", np.linspace(0.0, math.pi, 7))
def test_wall_force_is_normal_and_grows_with_depth(angle: float) -> None:
    wall = _wall()
    n = np.array([math.cos(angle), math.sin(angle)])
    k_n = n @ np.diag([120.0, 150.0]) @ n
    previous = 0.0
    for depth in (1e-4, 1e-3, 1e-2, 5e-2):
        F = wall.compute_force((0.76 + depth) * n, Z, Reference(Z, Z, Z))
        assert F[0] * n[1] - F[1] * n[0] == pytest.approx(0.0, abs=1e-12)
        assert F @ n == pytest.approx(k_n * depth, rel=1e-9)
        assert F @ n > previous
        previous = F @ n
    assert wall.normal_stiffness(0.8 * n) == pytest.approx(k_n)


def test_wall_damping_never_pulls() -> None:
    wall = _wall(damping=100.0)
    n = np.array([0.0, 1.0])
    X = (0.76 + 0.001) * n
    # Leaving the wall fast: spring 0.15 N, damper −100 N·s/m × 1 m/s -> clipped to zero.
    assert not wall.compute_force(X, -1.0 * n, Reference(Z, Z, Z)).any()
    assert wall.compute_force(X, 0.01 * n, Reference(Z, Z, Z)) @ n == pytest.approx(0.15 + 1.0)


def test_walls_are_passive() -> None:
    assert CircularWall.passive and _tilted().passive


def test_to_params_and_from_params_rebuild_the_same_wall(robot) -> None:
    wall = _tilted()
    table = wall.to_params()
    params = check_table(CircularWall.KEYS, table, "environment")
    rebuilt = CircularWall.from_params(params, _context(robot, pinforce.CircleArc()))
    assert rebuilt.to_params() == table
    rng = np.random.default_rng(21)
    X = _on_ring(wall, rng.uniform(0.6, 0.8, 200), rng.uniform(-math.pi, math.pi, 200))
    inside = 0
    for x, v in zip(X, rng.normal(scale=0.2, size=(200, 2)), strict=True):
        ref = Reference(rng.normal(size=2), rng.normal(size=2), rng.normal(size=2))
        F = wall.compute_force(x, v, ref)
        np.testing.assert_array_equal(rebuilt.compute_force(x, v, ref), F)
        inside += bool(F.any())
    assert inside > 50  # the states do test the contact force, friction included
    np.testing.assert_array_equal(rebuilt.penetration(X), wall.penetration(X))


def test_penetration_is_positive_inside_the_solid_outside_the_circle() -> None:
    wall = _tilted()
    angles = np.linspace(-math.pi, math.pi, 13)
    for r in (0.1, 0.69, 0.7, 0.71, 1.2):
        np.testing.assert_allclose(
            wall.penetration(_on_ring(wall, np.full(13, r), angles)), r - 0.7, atol=ulps(r)
        )
    assert wall.penetration(wall.center + np.array([0.0, 0.75]))[0] == pytest.approx(0.05)
    assert wall.penetration(wall.center + np.array([0.3, 0.0]))[0] == pytest.approx(-0.4)


def test_normal_is_unit_and_points_out_of_the_solid() -> None:
    wall = _tilted()
    rng = np.random.default_rng(4)
    for x in _on_ring(wall, rng.uniform(0.3, 1.0, 40), rng.uniform(-math.pi, math.pi, 40)):
        n = wall.normal(x)
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=ulps(n))
        # Along n the penetration falls at unit rate: n points out of the solid, towards the centre.
        for eps in (1e-3, 1e-2):
            assert wall.penetration(x + eps * n)[0] == pytest.approx(wall.penetration(x)[0] - eps, abs=1e-12)
        np.testing.assert_allclose(n, (wall.center - x) / np.linalg.norm(wall.center - x), atol=ulps(n))


def test_expected_force_is_the_nominal_normal_stiffness_times_depth() -> None:
    wall = _tilted()
    Xd = _on_ring(wall, np.full(9, 0.73), np.linspace(0.0, 2.0 * math.pi, 9))
    expected = wall.expected_force(Xd)
    for x, f in zip(Xd, expected, strict=True):
        n = wall.normal(x)
        assert f == pytest.approx(float(n @ np.array(KE) @ n) * 0.03, rel=1e-14)
    # Against a wall of exactly its nominal stiffness, at rest at a pressed reference, the wall pushes that.
    nominal = CircularWall([0.05, -0.02], 0.7, KE, 0.0, 5.0, 0.0, 0.02, 0.03)
    pressed = nominal.press(pinforce.CircleArc(center=[0.05, -0.02], radius=0.7))
    for t in np.linspace(0.0, 1.0, 7):
        x = pressed.sample(t).Xd
        F = nominal.compute_force(x, Z, Reference(x, Z, Z))
        assert np.linalg.norm(F) == pytest.approx(nominal.expected_force(x)[0], rel=1e-12)


def test_surface_is_the_whole_circle() -> None:
    wall = _tilted()
    surface = wall.surface(np.zeros((3, 2)))
    np.testing.assert_allclose(wall.penetration(surface.vertices), 0.0, atol=ulps(surface.vertices))
    np.testing.assert_allclose(
        surface.vertices[0], surface.vertices[-1], atol=ulps(surface.vertices)
    )  # closed
    np.testing.assert_array_equal(surface.faces[:, 1] - surface.faces[:, 0], 1)  # a polyline of segments
    assert surface.faces.max() == len(surface.vertices) - 1


@pytest.mark.parametrize(
    "trajectory",
    [
        pinforce.CircleArc(center=[0.05, -0.02], radius=0.7, sweep=2 * math.pi),  # on the surface
        pinforce.CircleArc(center=[0.1, 0.0], radius=0.5),  # not about the wall's centre
        pinforce.Segment([0.3, 0.4], [-0.2, 0.5], 1.0),
    ],
)
def test_press_puts_the_reference_depth_beyond_the_surface(trajectory: pinforce.Trajectory) -> None:
    wall = _tilted()
    pressed = wall.press(trajectory)
    for t in np.linspace(0.0, 1.0, 21):
        before, after = (
            wall.penetration(trajectory.sample(t).Xd)[0],
            wall.penetration(pressed.sample(t).Xd)[0],
        )
        assert after == pytest.approx(before + 0.03, abs=ulps(wall.radius, n=32))
    if trajectory.circle() is not None and np.allclose(trajectory.circle()[0], wall.center):
        assert pressed.circle()[1] == pytest.approx(0.73, abs=ulps(0.73))
        for t in np.linspace(0.0, 1.0, 21):
            assert wall.penetration(pressed.sample(t).Xd)[0] == pytest.approx(
                0.03, abs=ulps(pressed.sample(t).Xd, n=32)
            )
    no_depth = CircularWall([0.05, -0.02], 0.7, KE, 0.0)
    assert no_depth.press(trajectory) is trajectory


def test_from_params_takes_the_centre_and_radius_of_the_trajectory_s_circle(robot) -> None:
    circle = pinforce.CircleArc(center=[0.1, -0.05], radius=0.6)
    wall = CircularWall.from_params(
        check_table(CircularWall.KEYS, {}, "environment"), _context(robot, circle)
    )
    np.testing.assert_array_equal(wall.center, [0.1, -0.05])
    assert wall.radius == 0.6 and wall.depth == 0.05  # the default depth
    only_radius = check_table(CircularWall.KEYS, {"radius": 0.65}, "environment")
    wall = CircularWall.from_params(only_radius, _context(robot, circle))
    np.testing.assert_array_equal(wall.center, [0.1, -0.05])
    assert wall.radius == 0.65
    both = check_table(CircularWall.KEYS, {"center": [0.0, 0.0], "radius": 0.7}, "environment")
    segment = pinforce.Segment([0.3, 0.4], [-0.2, 0.5], 1.0)
    assert CircularWall.from_params(both, _context(robot, segment)).radius == 0.7


def test_from_params_refuses_a_trajectory_on_no_circle(robot) -> None:
    segment = pinforce.Segment([0.3, 0.4], [-0.2, 0.5], 1.0)
    for table in ({}, {"radius": 0.7}, {"center": [0.0, 0.0]}):
        params = check_table(CircularWall.KEYS, table, "environment")
        with pytest.raises(pinforce.PinforceError, match=r"environment\.center.*'segment' lies on no circle"):
            CircularWall.from_params(params, _context(robot, segment))


def test_from_params_refuses_a_three_dimensional_task_space() -> None:
    flat = pinforce.Robot.from_urdf(PLANAR3, "tip", "xyz")
    params = check_table(CircularWall.KEYS, {"center": [0.0, 0.0], "radius": 0.7}, "environment")
    with pytest.raises(pinforce.PinforceError, match="2-D task space; use type = 'plane'"):
        CircularWall.from_params(params, _context(flat, pinforce.FixedPoint([0.1, 0.0, 0.2])))


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (([0, 0, 0], 0.7, 1.0, 0.0), "2 coordinates"),
        (([0, 0], 0.0, 1.0, 0.0), "radius must be positive"),
        (([0, 0], 0.7, 1.0, 0.0, -1.0), "damping must be >= 0"),
        (([0, 0], 0.7, 1.0, 0.0, 0.0, 0.0, 0.01, -0.01), "depth must be >= 0"),
    ],
)
def test_bad_walls_are_refused(args, pattern: str) -> None:
    with pytest.raises(pinforce.PinforceError, match=pattern):
        CircularWall(*args)
