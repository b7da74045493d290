"""Law (8)-(9): its terms, its gravity compensation, and its continuity in the state."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from pinforce.robot.model import KinematicState
from pinforce.world.trajectories.base import Reference


def _state(robot: pinforce.Robot, q: np.ndarray, v: np.ndarray) -> KinematicState:
    return robot.update(q, v)


def _terms(ctrl: pinforce.Controller, out: pinforce.ControlOutput) -> dict:
    return dict(zip([t.name for t in ctrl.terms], out.terms, strict=True))


def test_at_zero_error_the_law_is_gravity_compensation(robot, paper_gains) -> None:
    q = np.array([0.8, -1.1, -0.6])
    s = _state(robot, q, np.zeros(3))
    ctrl = pinforce.RobustTrackingController(paper_gains)
    out = ctrl.compute(s, Reference(s.X, np.zeros(2), np.zeros(2)))
    terms = _terms(ctrl, out)
    np.testing.assert_allclose(out.U, robot.gravity(q), atol=1e-12)
    assert terms["sigma"] == 0.0 and not terms["U_pd"].any() and not terms["U_robust"].any()


def test_terms_are_those_of_law_8(robot, paper_gains) -> None:
    rng = np.random.default_rng(5)
    g = paper_gains
    for _ in range(10):
        q, v = rng.uniform(-2, 2, 3), rng.normal(size=3)
        s = _state(robot, q, v)
        ref = Reference(s.X + rng.normal(scale=0.05, size=2), rng.normal(size=2), rng.normal(size=2))
        ctrl = pinforce.RobustTrackingController(g)
        out = ctrl.compute(s, ref)
        terms = _terms(ctrl, out)
        e, e_dot = ref.Xd - s.X, ref.Xd_dot - s.Xdot
        sigma = g.C @ (e_dot + g.Lambda @ e)
        J = robot.jacobian(q)
        assert terms["sigma"] == pytest.approx(sigma)
        np.testing.assert_allclose(terms["U_pd"], J.T @ (g.Kp @ e + g.Kv @ e_dot), atol=1e-10)
        np.testing.assert_allclose(terms["U_robust"], J.T @ e_dot * g.K * sigma * np.sign(sigma), atol=1e-10)
        np.testing.assert_allclose(out.U, terms["U_pd"] + terms["U_robust"] + robot.gravity(q), atol=1e-10)


def test_robust_term_is_continuous_across_sigma_zero(robot, paper_gains) -> None:
    """σ sign(σ) = |σ|: the command changes by O(δ) when σ crosses zero (no chattering)."""
    q, v = np.array([0.8, -1.1, -0.6]), np.array([0.3, -0.2, 0.1])
    s = _state(robot, q, v)
    ctrl = pinforce.RobustTrackingController(paper_gains)
    # Choose Xd_dot so that σ = 0 exactly, then perturb it by ±δ along C.
    base = Reference(s.X + np.array([0.01, -0.02]), s.Xdot.copy(), np.zeros(2))
    sigma0 = _terms(ctrl, ctrl.compute(s, base))["sigma"]
    shift = -sigma0 * paper_gains.C / (paper_gains.C @ paper_gains.C)
    for delta in (1e-3, 1e-6):
        outs = [
            ctrl.compute(
                s, Reference(base.Xd, base.Xd_dot + shift + sign * delta * paper_gains.C, base.Xd_ddot)
            )
            for sign in (-1, 1)
        ]
        assert _terms(ctrl, outs[0])["sigma"] < 0 < _terms(ctrl, outs[1])["sigma"]
        jump = np.abs(outs[1].U - outs[0].U).max()
        assert jump < 2e3 * delta  # Lipschitz: the jump vanishes with δ


def test_gain_dimension_check(paper_gains) -> None:
    with pytest.raises(pinforce.InvalidGain, match="p = 3"):
        pinforce.RobustTrackingController(paper_gains).check_dimension(3)


def test_terms_are_declared_with_their_units_and_sizes(paper_gains) -> None:
    ctrl = pinforce.RobustTrackingController(paper_gains)
    assert [(t.name, t.unit, t.size) for t in ctrl.terms] == [
        ("U_pd", "N·m", "n"),
        ("U_robust", "N·m", "n"),
        ("sigma", "m/s", "1"),
    ]


def test_its_precondition_is_condition_10_and_v_17_is_its_lyapunov_function(paper_gains) -> None:
    ctrl = pinforce.RobustTrackingController(paper_gains)
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    (condition,) = ctrl.preconditions(env)
    expected = pinforce.condition_10(paper_gains.Kp, paper_gains.Kv, env.Ke, env.delta_Ke)
    assert condition.key == "condition_10" and condition.holds == expected.holds
    np.testing.assert_array_equal(condition.eigenvalues, expected.eigenvalues)
    lyap = ctrl.lyapunov(env)
    np.testing.assert_array_equal(lyap.K1, paper_gains.Kp - env.Ke - env.delta_Ke)
    assert lyap.K == paper_gains.K
    # Condition (10) is checked against the wall's stiffness too.
    stiff = pinforce.CircularWall([0, 0], 0.76, [100, 100], [250, 50])
    assert not ctrl.preconditions(stiff)[0].holds
