"""Force model (7): F = (Ke + ΔKe)(Xd − X), everywhere, pushing the robot away from Xd; not passive."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import ulps
from pinforce.schema import check_table
from pinforce.world.environments import PaperForceModel
from pinforce.world.trajectories.base import Reference

Z = np.zeros(2)


def test_paper_model_sign_pushes_the_robot_away_from_xd() -> None:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    X, Xd = np.array([0.5, 0.1]), np.array([0.6, 0.1])
    F = env.compute_force(X, Z, Reference(Xd, Z, Z))
    np.testing.assert_allclose(F, [120 * 0.1, 0.0])
    # The robot feels −F, directed from Xd towards X: away from the target.
    assert (-F) @ (X - Xd) > 0


def test_it_acts_everywhere_and_is_linear_in_the_error() -> None:
    env = PaperForceModel([[100, 10], [10, 150]], [20, 50], 2)
    rng = np.random.default_rng(6)
    for _ in range(20):
        X, Xd, Xdot = rng.normal(size=(3, 2))
        F = env.compute_force(X, Xdot, Reference(Xd, Z, Z))
        np.testing.assert_allclose(
            F, np.array([[120, 10], [10, 200]]) @ (Xd - X), rtol=1e-14, atol=ulps(F, n=16)
        )
        assert not env.compute_force(Xd, Xdot, Reference(Xd, Z, Z)).any()  # no force at Xd, at any speed


def test_it_is_not_passive() -> None:
    """The spring pushes away from Xd: the robot gains energy moving away, so (7) supplies it."""
    env = PaperForceModel([100, 100], [20, 50], 2)
    assert not env.passive and not PaperForceModel.passive
    X, Xd = np.array([0.5, 0.1]), np.array([0.6, 0.1])
    Xdot = X - Xd  # moving away from Xd
    power_to_robot = float(-env.compute_force(X, Xdot, Reference(Xd, Z, Z)) @ Xdot)
    assert power_to_robot > 0


def test_it_has_no_surface() -> None:
    env = PaperForceModel(100, 20, 2)
    X = np.array([[0.5, 0.1], [0.2, 0.3]])
    assert env.penetration(X) is None and env.normal(X[0]) is None
    assert env.surface(X) is None and env.expected_force(X) is None
    circle = pinforce.CircleArc()
    assert env.press(circle) is circle  # the reference is the target of (7) as given


def test_to_params_and_from_params_rebuild_the_same_forces(robot) -> None:
    env = PaperForceModel([[100, 10], [10, 150]], [20, 50], 2)
    table = env.to_params()
    params = check_table(PaperForceModel.KEYS, table, "environment")
    rebuilt = PaperForceModel.from_params(
        params, pinforce.EnvironmentContext(robot, Path("."), pinforce.CircleArc())
    )
    assert rebuilt.to_params() == table
    rng = np.random.default_rng(9)
    for X, Xdot, Xd in rng.normal(size=(50, 3, 2)):
        ref = Reference(Xd, Z, Z)
        np.testing.assert_array_equal(rebuilt.compute_force(X, Xdot, ref), env.compute_force(X, Xdot, ref))


def test_from_params_checks_the_stiffness_shape(robot) -> None:
    params = check_table(PaperForceModel.KEYS, {"Ke": [100, 100, 100]}, "environment")
    with pytest.raises(pinforce.InvalidGain, match=r"Ke has shape \(3,\); expected 2 diagonal entries"):
        PaperForceModel.from_params(
            params, pinforce.EnvironmentContext(robot, Path("."), pinforce.CircleArc())
        )
