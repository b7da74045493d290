"""The planar spring wall: no penetration, no force; a push along the normal that grows with depth;
its geometry, how it presses the reference, its table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PLANAR3, ulps
from pinforce.schema import check_table
from pinforce.world.environments import PlaneWall
from pinforce.world.trajectories.base import Reference

Z3 = np.zeros(3)
REF = Reference(Z3, Z3, Z3)
KE2 = [[100.0, 10.0], [10.0, 150.0]]


def _table(damping: float = 0.0) -> pinforce.PlaneWall:
    return pinforce.PlaneWall([0.4, 0.0, 0.2], [0.0, 0.0, 2.0], [1000.0] * 3, [200.0, 200.0, 500.0], damping)


def _tilted(p: int = 2) -> PlaneWall:
    """A slanted wall with every key in use: anisotropic, damped, with friction and a pressed reference."""
    if p == 2:
        return PlaneWall([0.1, 0.3], [0.3, 1.0], KE2, [20.0, 50.0], 5.0, 0.2, 0.02, 0.004)
    return PlaneWall(
        [0.4, 0.0, 0.2], [0.2, -0.3, 1.0], [[1000, 50, 0], [50, 800, 0], [0, 0, 900]], 200.0, 5.0, 0.3
    )


def _context(robot, trajectory: pinforce.Trajectory) -> pinforce.EnvironmentContext:
    return pinforce.EnvironmentContext(robot, Path("."), trajectory)


def test_no_force_above_the_surface() -> None:
    wall = _table(damping=5.0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        X = rng.uniform(-1, 1, 3)
        X[2] = 0.2 + abs(X[2]) + 1e-9
        assert not wall.compute_force(X, rng.normal(size=3), REF).any()


def test_force_is_along_the_normal_and_grows_with_depth() -> None:
    wall = _table()
    assert wall.normal_stiffness == 1500.0
    forces = [wall.compute_force(np.array([0.1, -0.3, 0.2 - d]), Z3, REF) for d in (1e-3, 2e-3, 4e-3)]
    for F, d in zip(forces, (1e-3, 2e-3, 4e-3), strict=True):
        np.testing.assert_allclose(F, [0.0, 0.0, -1500.0 * d])  # the tool pushes the table down
    assert wall.penetration(np.array([0.0, 0.0, 0.19])) == pytest.approx(0.01)


def test_damping_and_the_wall_never_pulls() -> None:
    wall = _table(damping=10.0)
    X = np.array([0.4, 0.0, 0.199])  # 1 mm in: spring 1.5 N
    np.testing.assert_allclose(wall.compute_force(X, np.array([0, 0, -0.1]), REF), [0, 0, -2.5])
    assert not wall.compute_force(X, np.array([0, 0, 1.0]), REF).any()  # leaving fast: no pull


def test_a_line_wall_in_two_dimensions() -> None:
    ceiling = pinforce.PlaneWall([0.0, 0.22], [0.0, -1.0], [200.0, 200.0], [50.0, 100.0], 0.0)
    np.testing.assert_allclose(ceiling.compute_force(np.array([0.05, 0.225]), np.zeros(2), REF), [0, 1.5])


def test_walls_are_passive() -> None:
    assert PlaneWall.passive and _tilted().passive


@pytest.mark.parametrize("axes", ["xz", "xyz"])
def test_to_params_and_from_params_rebuild_the_same_wall(axes: str) -> None:
    robot = pinforce.Robot.from_urdf(PLANAR3, "tip", axes)
    wall = _tilted(robot.p)
    table = wall.to_params()
    params = check_table(PlaneWall.KEYS, table, "environment")
    rebuilt = PlaneWall.from_params(params, _context(robot, pinforce.FixedPoint(wall.point)))
    again = rebuilt.to_params()
    # The unit normal is normalised again on the way back: the same to the last bit or two.
    np.testing.assert_allclose(
        again.pop("normal"), table["normal"], rtol=0.0, atol=ulps(table["normal"], n=2)
    )
    assert again == {k: v for k, v in table.items() if k != "normal"}
    rng = np.random.default_rng(8)
    X = wall.point + rng.normal(scale=0.01, size=(200, robot.p))
    inside = 0
    for x, v in zip(X, rng.normal(scale=0.2, size=(200, robot.p)), strict=True):
        ref = Reference(*rng.normal(size=(3, robot.p)))
        F = wall.compute_force(x, v, ref)
        np.testing.assert_allclose(rebuilt.compute_force(x, v, ref), F, rtol=1e-12, atol=ulps(F))
        inside += bool(F.any())
    assert inside > 50  # the states do test the contact force (and friction, where it is on)
    np.testing.assert_allclose(rebuilt.penetration(X), wall.penetration(X), rtol=0.0, atol=ulps(X, n=2))


def test_from_params_needs_points_of_the_task_space(robot) -> None:
    params = check_table(PlaneWall.KEYS, {"point": [0.0, 0.0, 0.2]}, "environment")  # normal: z by default
    with pytest.raises(pinforce.PinforceError, match=r"need 2 coordinates.*got 3 and 3"):
        PlaneWall.from_params(params, _context(robot, pinforce.FixedPoint([0.5, 0.2])))


@pytest.mark.parametrize("p", [2, 3])
def test_penetration_sign_and_value(p: int) -> None:
    wall = _tilted(p)
    n = wall.unit_normal
    for depth in (-0.1, -1e-3, 0.0, 2e-3, 0.05):
        X = wall.point - depth * n + (0.3 * np.roll(n, 1) - (np.roll(n, 1) @ n) * 0.3 * n)  # tangential shift
        assert wall.penetration(X)[0] == pytest.approx(depth, abs=ulps(X))
    assert wall.penetration(wall.point + 0.01 * n)[0] < 0 < wall.penetration(wall.point - 0.01 * n)[0]


@pytest.mark.parametrize("p", [2, 3])
def test_normal_is_unit_and_points_out_of_the_solid(p: int) -> None:
    wall = _tilted(p)
    given = np.array([0.3, 1.0]) if p == 2 else np.array([0.2, -0.3, 1.0])
    rng = np.random.default_rng(2)
    for x in wall.point + rng.normal(scale=0.1, size=(20, p)):
        n = wall.normal(x)
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=ulps(n))
        np.testing.assert_allclose(n, given / np.linalg.norm(given), atol=ulps(n))
        for eps in (1e-3, 1e-2):  # along n the penetration falls at unit rate
            assert wall.penetration(x + eps * n)[0] == pytest.approx(
                wall.penetration(x)[0] - eps, abs=ulps(x, n=32)
            )
    np.testing.assert_array_equal(wall.normal(wall.point), wall.unit_normal)


@pytest.mark.parametrize("p", [2, 3])
def test_expected_force_is_the_nominal_normal_stiffness_times_depth(p: int) -> None:
    wall = PlaneWall(_tilted(p).point, _tilted(p).unit_normal, _tilted(p).Ke, 0.0, 5.0, 0.0, 0.01, 0.004)
    n = wall.unit_normal
    Xd = wall.point + np.random.default_rng(1).normal(scale=0.1, size=(7, p))
    expected = float(n @ wall.Ke @ n) * 0.004
    np.testing.assert_allclose(wall.expected_force(Xd), expected, rtol=0.0, atol=ulps(expected, n=4.5))
    # Against a wall of exactly its nominal stiffness, at rest at the pressed reference, the wall pushes that.
    pressed = wall.press(pinforce.FixedPoint(wall.point))
    x = pressed.sample(0.0).Xd
    F = wall.compute_force(x, np.zeros(p), Reference(x, np.zeros(p), np.zeros(p)))
    assert np.linalg.norm(F) == pytest.approx(wall.expected_force(x)[0], rel=1e-12)


@pytest.mark.parametrize("p", [2, 3])
def test_surface_vertices_lie_on_the_surface_and_span_the_path(p: int) -> None:
    wall = _tilted(p)
    path = wall.point + np.random.default_rng(5).normal(scale=0.2, size=(30, p))
    surface = wall.surface(path)
    np.testing.assert_allclose(wall.penetration(surface.vertices), 0.0, atol=ulps(surface.vertices))
    assert surface.faces.shape == ((1, 2) if p == 2 else (2, 3))
    # The drawn part reaches past the path's projection onto the surface.
    projected = path + np.outer(wall.penetration(path), wall.unit_normal)
    lo, hi = surface.vertices.min(axis=0), surface.vertices.max(axis=0)
    if p == 2:
        assert np.all(projected.min(axis=0) >= lo - 1e-12) and np.all(projected.max(axis=0) <= hi + 1e-12)
    else:
        u, w, _ = pinforce.plane_basis(wall.unit_normal)
        corners = surface.vertices @ np.stack([u, w]).T
        inside = projected @ np.stack([u, w]).T
        assert np.all(inside.min(axis=0) >= corners.min(axis=0)) and np.all(
            inside.max(axis=0) <= corners.max(axis=0)
        )


@pytest.mark.parametrize("p", [2, 3])
def test_press_puts_the_reference_depth_into_the_solid(p: int) -> None:
    tilted = _tilted(p)
    wall = PlaneWall(tilted.point, tilted.unit_normal, tilted.Ke, tilted.delta_Ke, 5.0, 0.0, 0.01, 0.004)
    along = (
        np.roll(wall.unit_normal, 1) - (np.roll(wall.unit_normal, 1) @ wall.unit_normal) * wall.unit_normal
    )
    on_surface = pinforce.Segment(wall.point - 0.2 * along, wall.point + 0.2 * along, 1.0)
    off_surface = pinforce.Segment(wall.point, wall.point + 0.3 * wall.unit_normal + 0.1 * along, 1.0)
    for trajectory in (on_surface, off_surface):
        pressed = wall.press(trajectory)
        for t in np.linspace(0.0, 1.0, 11):
            ref, moved = trajectory.sample(t), pressed.sample(t)
            assert wall.penetration(moved.Xd)[0] == pytest.approx(
                wall.penetration(ref.Xd)[0] + 0.004, abs=ulps(ref.Xd)
            )
            np.testing.assert_array_equal(moved.Xd_dot, ref.Xd_dot)
    for t in np.linspace(0.0, 1.0, 11):
        assert wall.penetration(wall.press(on_surface).sample(t).Xd)[0] == pytest.approx(
            0.004, abs=ulps(wall.point)
        )
    assert PlaneWall(wall.point, wall.unit_normal, 1.0, 0.0).press(on_surface) is on_surface


@pytest.mark.parametrize(
    "args, pattern",
    [
        (([0, 0, 0], [0, 0], 1.0, 0.0), "same size"),
        (([0, 0, 0], [0, 0, 0], 1.0, 0.0), "non-zero"),
        (([0, 0, 0], [0, 0, 1], 1.0, 0.0, -1.0), "damping"),
        (([0, 0, 0], [0, 0, 1], 1.0, 0.0, 0.0, 0.0, 0.01, -0.01), "depth must be >= 0"),
    ],
)
def test_bad_walls_are_refused(args, pattern: str) -> None:
    with pytest.raises(pinforce.PinforceError, match=pattern):
        pinforce.PlaneWall(*args)
