"""The planar spring wall: no penetration, no force; a push along the normal that grows with depth."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from pinforce.trajectory import Reference

Z3 = np.zeros(3)
REF = Reference(Z3, Z3, Z3)


def _table(damping: float = 0.0) -> pinforce.PlaneWall:
    return pinforce.PlaneWall([0.4, 0.0, 0.2], [0.0, 0.0, 2.0], [1000.0] * 3, [200.0, 200.0, 500.0], damping)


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


@pytest.mark.parametrize(
    "args, pattern",
    [
        (([0, 0, 0], [0, 0], 1.0, 0.0), "same size"),
        (([0, 0, 0], [0, 0, 0], 1.0, 0.0), "non-zero"),
        (([0, 0, 0], [0, 0, 1], 1.0, 0.0, -1.0), "damping"),
    ],
)
def test_bad_walls_are_refused(args, pattern: str) -> None:
    with pytest.raises(pinforce.PinforceError, match=pattern):
        pinforce.PlaneWall(*args)
