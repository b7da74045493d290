"""Task-space PD control: law (8) with K = 0, with condition (10) as its precondition and V (17)
as its Lyapunov function."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinforce
from pinforce.schema import check_table
from pinforce.world.trajectories.base import Reference

KP, KV = [300.0, 500.0], [200.0, 350.0]
Q0 = np.array([0.8, -1.1, -0.6])


def _pd() -> pinforce.PDController:
    return pinforce.PDController(KP, KV, 2)


def _robust_without_k() -> pinforce.RobustTrackingController:
    return pinforce.RobustTrackingController(
        pinforce.RobustGains.from_values(2, KP, KV, [10, 10], 0.0, [1, 1])
    )


def test_it_is_law_8_with_k_zero_bit_for_bit(robot) -> None:
    pd, law = _pd(), _robust_without_k()
    rng = np.random.default_rng(17)
    for _ in range(50):
        s = robot.update(rng.uniform(-np.pi, np.pi, 3), rng.normal(scale=2.0, size=3))
        ref = Reference(s.X + rng.normal(scale=0.1, size=2), rng.normal(size=2), rng.normal(size=2))
        a, b = pd.compute(s, ref), law.compute(s, ref)
        np.testing.assert_array_equal(a.U, b.U)
        np.testing.assert_array_equal(a.terms[0], b.terms[0])  # U_pd
        assert not b.terms[1].any()  # law (8)'s robust term vanishes with K = 0
    assert [t.name for t in pd.terms] == ["U_pd"]


def test_its_precondition_is_condition_10(robot) -> None:
    pd = _pd()
    for delta_Ke, holds in (([20.0, 50.0], True), ([250.0, 50.0], False)):
        env = pinforce.PaperForceModel([100, 100], delta_Ke, 2)
        (condition,) = pd.preconditions(env)
        expected = pinforce.condition_10(np.diag(KP), np.diag(KV), env.Ke, env.delta_Ke)
        assert condition.key == "condition_10" and condition.title == "condition (10)"
        assert condition.holds is holds and condition.holds == expected.holds
        assert condition.margin == expected.margin
        np.testing.assert_array_equal(condition.eigenvalues, expected.eigenvalues)
        assert [c.summary() for c in _robust_without_k().preconditions(env)] == [condition.summary()]


def test_v_17_with_k_zero_is_its_lyapunov_function(robot) -> None:
    """Regulation under force model (7): V never rises and its rate is (24) without the K term."""
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    pd = _pd()
    lyap = pd.lyapunov(env)
    assert lyap.K == 0.0
    np.testing.assert_array_equal(lyap.K1, np.diag(KP) - env.Ke - env.delta_Ke)
    target = pinforce.FixedPoint(robot.position(Q0) + np.array([0.05, -0.04]))
    loop = pinforce.ClosedLoop(robot, pd, env, target)
    res = pinforce.simulate(loop, Q0, duration=2.0, dt=2.5e-4, lyapunov=lyap)
    rises = np.diff(res.V)
    print(f"PD: V {res.V[0]:.4f} J -> {res.V[-1]:.4f} J, largest step-to-step rise {rises.max():.2e} J")
    assert res.status == "completed"
    assert rises.max() < 1e-12 * res.V[0]
    assert res.V[-1] < 0.05 * res.V[0]
    Y_dot = res.Xdot - res.Xd_dot
    numerical = (res.V[2:] - res.V[:-2]) / (2 * res.dt)
    predicted = np.array([lyap.rate(Y_dot[k], 0.0) for k in range(1, len(res.t) - 1)])
    settled = res.t[1:-1] > 0.02
    gap = np.abs(numerical - predicted) / np.abs(predicted).max()
    assert gap[settled].max() < 5e-5


def test_from_params_and_gain_checks(robot) -> None:
    params = check_table(pinforce.PDController.KEYS, {"Kp": KP, "Kv": KV}, "controller")
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    context = pinforce.ControllerContext(robot, Path("."), pinforce.FixedPoint([0.5, 0.2]), env, robot, Q0)
    built = pinforce.PDController.from_params(params, context)
    np.testing.assert_array_equal(built.Kp, np.diag(KP))
    np.testing.assert_array_equal(built.Kv, np.diag(KV))
    with pytest.raises(pinforce.InvalidGain, match=r"Kv must be positive definite \(condition \(10\)\)"):
        pinforce.PDController(KP, [200.0, 0.0], 2)
    with pytest.raises(pinforce.InvalidGain, match="Kp must be positive semidefinite"):
        pinforce.PDController([-1.0, 500.0], KV, 2)
