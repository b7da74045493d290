"""Free space: no force, no surface, nothing to press the reference into; built from an empty table."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pinforce
from pinforce.schema import check_table
from pinforce.world.environments import FreeSpace
from pinforce.world.trajectories.base import Reference

Z = np.zeros(2)


def test_free_space_has_no_force() -> None:
    assert not pinforce.FreeSpace(2).compute_force(np.ones(2), np.ones(2), Reference(Z, Z, Z)).any()
    rng = np.random.default_rng(0)
    env = FreeSpace(3)
    for X, Xdot, Xd in rng.normal(size=(20, 3, 3)):
        assert not env.compute_force(X, Xdot, Reference(Xd, Xd, Xd)).any()


def test_it_has_no_stiffness_no_surface_and_is_passive() -> None:
    env = FreeSpace(2)
    assert env.passive and env.p == 2
    np.testing.assert_array_equal(env.stiffness, np.zeros((2, 2)))
    X = np.array([[0.5, 0.1], [0.2, 0.3]])
    assert env.penetration(X) is None and env.normal(X[0]) is None
    assert env.surface(X) is None and env.expected_force(X) is None
    circle = pinforce.CircleArc()
    assert env.press(circle) is circle


def test_it_is_rebuilt_from_its_empty_table(robot) -> None:
    assert FreeSpace(2).to_params() == {}
    params = check_table(FreeSpace.KEYS, FreeSpace(2).to_params(), "environment")
    env = FreeSpace.from_params(params, pinforce.EnvironmentContext(robot, Path("."), pinforce.CircleArc()))
    assert env.p == robot.p
    assert not env.compute_force(np.ones(2), np.ones(2), Reference(Z, Z, Z)).any()
