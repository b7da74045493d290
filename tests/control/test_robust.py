"""Law (8)-(9): its terms, its gravity compensation, and its continuity in the state."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from pinforce.robot import KinematicState
from pinforce.trajectory import Reference


def _state(robot: pinforce.Robot, q: np.ndarray, v: np.ndarray) -> KinematicState:
    return robot.update(q, v)


def test_at_zero_error_the_law_is_gravity_compensation(robot, paper_gains) -> None:
    q = np.array([0.8, -1.1, -0.6])
    s = _state(robot, q, np.zeros(3))
    out = pinforce.RobustTrackingController(paper_gains).compute(s, Reference(s.X, np.zeros(2), np.zeros(2)))
    np.testing.assert_allclose(out.U, robot.gravity(q), atol=1e-12)
    assert out.sigma == 0.0 and not out.U_pd.any() and not out.U_robust.any()


def test_terms_are_those_of_law_8(robot, paper_gains) -> None:
    rng = np.random.default_rng(5)
    g = paper_gains
    for _ in range(10):
        q, v = rng.uniform(-2, 2, 3), rng.normal(size=3)
        s = _state(robot, q, v)
        ref = Reference(s.X + rng.normal(scale=0.05, size=2), rng.normal(size=2), rng.normal(size=2))
        out = pinforce.RobustTrackingController(g).compute(s, ref)
        e, e_dot = ref.Xd - s.X, ref.Xd_dot - s.Xdot
        sigma = g.C @ (e_dot + g.Lambda @ e)
        J = robot.jacobian(q)
        assert out.sigma == pytest.approx(sigma)
        np.testing.assert_allclose(out.U_pd, J.T @ (g.Kp @ e + g.Kv @ e_dot), atol=1e-10)
        np.testing.assert_allclose(out.U_robust, J.T @ e_dot * g.K * sigma * np.sign(sigma), atol=1e-10)
        np.testing.assert_allclose(out.U, out.U_pd + out.U_robust + robot.gravity(q), atol=1e-10)


def test_robust_term_is_continuous_across_sigma_zero(robot, paper_gains) -> None:
    """σ sign(σ) = |σ|: the command changes by O(δ) when σ crosses zero (no chattering)."""
    q, v = np.array([0.8, -1.1, -0.6]), np.array([0.3, -0.2, 0.1])
    s = _state(robot, q, v)
    ctrl = pinforce.RobustTrackingController(paper_gains)
    # Choose Xd_dot so that σ = 0 exactly, then perturb it by ±δ along C.
    base = Reference(s.X + np.array([0.01, -0.02]), s.Xdot.copy(), np.zeros(2))
    sigma0 = ctrl.compute(s, base).sigma
    shift = -sigma0 * paper_gains.C / (paper_gains.C @ paper_gains.C)
    for delta in (1e-3, 1e-6):
        outs = [
            ctrl.compute(
                s, Reference(base.Xd, base.Xd_dot + shift + sign * delta * paper_gains.C, base.Xd_ddot)
            )
            for sign in (-1, 1)
        ]
        assert outs[0].sigma < 0 < outs[1].sigma
        jump = np.abs(outs[1].U - outs[0].U).max()
        assert jump < 2e3 * delta  # Lipschitz: the jump vanishes with δ


def test_gain_dimension_check(paper_gains) -> None:
    with pytest.raises(pinforce.InvalidGain, match="p = 3"):
        pinforce.RobustTrackingController(paper_gains).check_dimension(3)
