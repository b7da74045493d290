"""Force model (7) with a stiffness step where the reference crosses a line."""

from __future__ import annotations

import numpy as np
import pytest

from pinforce.errors import ScenarioError
from pinforce.world.environments.stiffness_step import SteppedForceModel
from pinforce.world.trajectories.base import Reference


def _ref(x: float) -> Reference:
    return Reference(np.array([x, 0.3]), np.zeros(2), np.zeros(2))


def test_the_stiffness_steps_where_the_reference_is_beyond_the_line() -> None:
    env = SteppedForceModel(100.0, 50.0, 2, 250.0, [-1.0, 0.0], 0.0)
    X = np.array([0.1, 0.25])
    before, after = _ref(0.2), _ref(-0.2)
    np.testing.assert_allclose(env.compute_force(X, np.zeros(2), before), 150.0 * (before.Xd - X))
    np.testing.assert_allclose(env.compute_force(X, np.zeros(2), after), 400.0 * (after.Xd - X))
    np.testing.assert_allclose(env.stiffness_at(X, after), 400.0 * np.eye(2))
    np.testing.assert_allclose(env.stiffness, 150.0 * np.eye(2))  # what condition (10) is built on
    assert not env.passive
    assert env.to_params()["step_delta_Ke"] == [[250.0, 0.0], [0.0, 250.0]]


def test_bad_steps_are_refused() -> None:
    with pytest.raises(ScenarioError, match="step_normal"):
        SteppedForceModel(100.0, 0.0, 2, 10.0, [0.0, 0.0], 0.0)
    with pytest.raises(ScenarioError, match="positive semidefinite"):
        SteppedForceModel(100.0, 0.0, 2, -200.0, [1.0, 0.0], 0.0)
