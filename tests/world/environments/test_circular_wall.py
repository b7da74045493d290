"""Environments: force model (7) and the unilateral circular wall."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pinforce
from pinforce.trajectory import Reference

Z = np.zeros(2)


def _wall(damping: float = 0.0) -> pinforce.CircularWall:
    return pinforce.CircularWall([0.0, 0.0], 0.76, [100.0, 100.0], [20.0, 50.0], damping)


def test_paper_model_sign_pushes_the_robot_away_from_xd() -> None:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    X, Xd = np.array([0.5, 0.1]), np.array([0.6, 0.1])
    F = env.compute_force(X, Z, Reference(Xd, Z, Z))
    np.testing.assert_allclose(F, [120 * 0.1, 0.0])
    # The robot feels −F, directed from Xd towards X: away from the target.
    assert (-F) @ (X - Xd) > 0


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


def test_free_space_has_no_force() -> None:
    assert not pinforce.FreeSpace(2).compute_force(np.ones(2), np.ones(2), Reference(Z, Z, Z)).any()
