"""The Lyapunov function (17) under regulation with force model (7): it never rises,
its rate is (24), and gains that break (10) let the error grow."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

import pinforce

Q0 = np.array([0.8, -1.1, -0.6])
OFFSET = np.array([0.05, -0.04])  # target 6.4 cm away from the start [m]


def _regulate(robot, Kp, duration: float, dt: float = 2.5e-4) -> tuple[pinforce.Result, pinforce.Lyapunov]:
    gains = pinforce.RobustGains.from_values(2, Kp, [200, 350], [10, 10], 30, [1, 1])
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    target = pinforce.FixedPoint(robot.position(Q0) + OFFSET)
    lyap = pinforce.Lyapunov(gains.Kp, gains.Kv, gains.K, env)
    law = pinforce.RobustTrackingController(gains)
    np.testing.assert_array_equal(law.lyapunov(env).K1, lyap.K1)  # the law's own Lyapunov function is (17)
    loop = pinforce.ClosedLoop(robot, law, env, target)
    return pinforce.simulate(loop, Q0, duration=duration, dt=dt, lyapunov=lyap), lyap


def test_v_never_increases_under_regulation(robot) -> None:
    res, _ = _regulate(robot, [300, 500], duration=2.0)
    rises = np.diff(res.V)
    print(f"V: {res.V[0]:.4f} J -> {res.V[-1]:.4f} J, largest step-to-step rise {rises.max():.2e} J")
    assert rises.max() < 1e-12 * res.V[0]
    assert res.V[-1] < 0.05 * res.V[0]
    assert res.error[-1] < 0.2 * res.error[0]


def test_v_rate_matches_equation_24(robot) -> None:
    res, lyap = _regulate(robot, [300, 500], duration=0.5)
    dt = res.dt
    numerical = (res.V[2:] - res.V[:-2]) / (2 * dt)
    Y_dot = res.Xdot - res.Xd_dot
    predicted = np.array([lyap.rate(Y_dot[k], res.terms["sigma"][k]) for k in range(1, len(res.t) - 1)])
    scale = np.abs(predicted).max()
    gap = np.abs(numerical - predicted) / scale
    # The central difference errs by dt^2/6 d3V/dt3, largest in the first steps after rest.
    settled = res.t[1:-1] > 0.02
    print(
        f"dV/dt against (24): largest gap {gap[settled].max():.2e} after 20 ms, {gap.max():.2e} overall, "
        f"of max |dV/dt| = {scale:.3f} W"
    )
    assert gap[settled].max() < 5e-5
    assert gap.max() < 1e-3
    # Integrated form: V(t) − V(0) = ∫ (24) dt, free of the difference quotient's error.
    rate = np.array([lyap.rate(Y_dot[k], res.terms["sigma"][k]) for k in range(len(res.t))])
    integral = cumulative_trapezoid(rate, res.t, initial=0.0)
    assert np.abs(res.V - res.V[0] - integral).max() < 1e-5 * res.V[0]
    assert predicted.max() <= 0.0


def test_gains_breaking_condition_10_let_the_error_grow(robot) -> None:
    # Kp = 60 N/m < Ke + ΔKe = (120, 150) N/m: K1 = Kp − Ke − ΔKe = diag(−60, −90) < 0.
    res, _ = _regulate(robot, [60, 60], duration=3.0, dt=5e-4)
    stable, _ = _regulate(robot, [300, 500], duration=3.0, dt=5e-4)
    print(
        f"error after 3 s: {res.error[-1]:.4f} m with (10) broken, {stable.error[-1]:.4f} m with it holding "
        f"(start {res.error[0]:.4f} m)"
    )
    assert res.error[-1] > 1.5 * res.error[0]
    half = len(res.t) // 2
    assert np.all(np.diff(res.error[half:]) > 0)
    assert stable.error[-1] < 0.2 * stable.error[0]


def test_v_is_17_and_its_rate_is_24_with_the_robust_term() -> None:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    Kp, Kv = np.diag([300.0, 500.0]), np.diag([200.0, 350.0])
    lyap = pinforce.Lyapunov(Kp, Kv, 30.0, env)
    np.testing.assert_array_equal(lyap.K1, np.diag([180.0, 350.0]))  # K1 = Kp − Ke − ΔKe
    Y, Y_dot = np.array([0.01, -0.02]), np.array([0.3, 0.1])
    assert lyap.value(1.5, Y) == pytest.approx(1.5 + 0.5 * (180.0 * 0.01**2 + 350.0 * 0.02**2), rel=1e-15)
    plain = -(200.0 * 0.3**2 + 350.0 * 0.1**2)
    assert lyap.rate(Y_dot, -0.4) == pytest.approx(plain - 30.0 * 0.4 * (0.3**2 + 0.1**2), rel=1e-15)
    assert pinforce.Lyapunov(Kp, Kv, 0.0, env).rate(Y_dot, -0.4) == pytest.approx(plain, rel=1e-15)


def test_values_over_many_samples_are_value_at_each() -> None:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    lyap = pinforce.Lyapunov(np.diag([300.0, 500.0]), np.diag([200.0, 350.0]), 30.0, env)
    rng = np.random.default_rng(3)
    T, Y = rng.uniform(0, 2, 6), rng.normal(0, 0.1, (6, 2))
    expected = [lyap.value(t, y) for t, y in zip(T, Y, strict=True)]
    np.testing.assert_allclose(lyap.values(T, Y), expected, rtol=1e-14)
