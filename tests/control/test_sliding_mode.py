"""First-order sliding mode: chattering with sign(s), none within a boundary layer."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import PAPER, ulps
from pinforce.world.trajectories.base import Reference

Q0 = np.array([0.8284, -1.1076, -0.6312])


def _gains(phi: float) -> pinforce.SlidingModeGains:
    return pinforce.SlidingModeGains.from_values(2, [300, 500], [200, 350], [10, 10], 10.0, phi)


def _total_variation_per_second(res: pinforce.Result) -> float:
    return float(np.abs(np.diff(res.U, axis=0)).sum() / (res.t[-1] - res.t[0]))


def test_chatters_without_a_boundary_layer_and_not_with_one(robot) -> None:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    tv = {}
    for phi in (0.0, 0.05):
        loop = pinforce.ClosedLoop(
            robot, pinforce.SlidingModeController(_gains(phi)), env, pinforce.CircleArc()
        )
        res = pinforce.simulate(loop, Q0, duration=0.6, dt=5e-4)
        assert res.status == "completed"
        tv[phi] = _total_variation_per_second(res)
    robust = pinforce.ClosedLoop(
        robot,
        pinforce.RobustTrackingController(
            pinforce.RobustGains.from_values(2, [300, 500], [200, 350], [10, 10], 30, [1, 1])
        ),
        env,
        pinforce.CircleArc(),
    )
    tv_robust = _total_variation_per_second(pinforce.simulate(robust, Q0, duration=0.6, dt=5e-4))
    print(
        f"total variation of U [N·m/s]: sign {tv[0.0]:.0f}, "
        f"boundary layer {tv[0.05]:.0f}, law (8) {tv_robust:.0f}"
    )
    assert tv[0.0] > 10 * tv[0.05]
    assert tv[0.05] < 3 * tv_robust


def test_switching_term_is_a_sign_or_a_saturation(robot) -> None:
    q, v = Q0, np.array([0.1, 0.2, -0.1])
    s = robot.update(q, v)
    JT = s.J.T
    for phi, expected in ((0.0, np.sign), (1.0, lambda x: np.clip(x, -1, 1))):
        ctrl = pinforce.SlidingModeController(_gains(phi))
        ref = Reference(s.X + np.array([0.001, -0.002]), s.Xdot + np.array([0.01, 0.0]), np.zeros(2))
        out = ctrl.compute(s, ref)
        terms = dict(zip([t.name for t in ctrl.terms], out.terms, strict=True))
        sv = (ref.Xd_dot - s.Xdot) + 10 * (ref.Xd - s.X)
        np.testing.assert_allclose(terms["s"], sv, atol=ulps(sv))
        np.testing.assert_allclose(terms["U_switch"], JT @ (10.0 * expected(sv / (phi or 1.0))), atol=1e-12)
        e, e_dot = ref.Xd - s.X, ref.Xd_dot - s.Xdot
        np.testing.assert_allclose(
            terms["U_pd"], JT @ (np.diag([300, 500]) @ e + np.diag([200, 350]) @ e_dot)
        )
        np.testing.assert_allclose(out.U, terms["U_pd"] + terms["U_switch"] + s.G, atol=1e-12)


def test_the_step_size_preflight_sees_its_pd_part_and_the_run_that_chatters_is_let_run(robot) -> None:
    """Inside a thin boundary layer the switching term's slope is η/φ: a linearisation would
    refuse every step, but the term is bounded by η and the run only chatters."""
    ctrl = pinforce.SlidingModeController(_gains(0.0))
    s = robot.update(Q0, np.array([0.1, 0.2, -0.1]))
    ref = Reference(s.X + np.array([0.001, -0.002]), s.Xdot, np.zeros(2))
    terms = dict(zip([t.name for t in ctrl.terms], ctrl.compute(s, ref).terms, strict=True))
    np.testing.assert_allclose(ctrl.linear_part().compute(s, ref).U, terms["U_pd"] + s.G, atol=1e-12)
    scenario = pinforce.load_scenario(
        PAPER, overrides={"controller.type": "sliding-mode", "controller.boundary_layer": 0.0}
    )
    assert pinforce.build(scenario).step is not None  # not refused


def test_it_declares_no_precondition_and_no_lyapunov_function() -> None:
    ctrl = pinforce.SlidingModeController(_gains(0.0))
    assert ctrl.preconditions(pinforce.PaperForceModel([100, 100], [20, 50], 2)) == []
    assert ctrl.lyapunov(pinforce.PaperForceModel([100, 100], [20, 50], 2)) is None
    assert [(t.name, t.size) for t in ctrl.terms] == [("U_pd", "n"), ("U_switch", "n"), ("s", "task")]


def test_gains_are_validated() -> None:
    with pytest.raises(pinforce.InvalidGain, match="boundary layer"):
        _gains(-0.1)
    with pytest.raises(pinforce.InvalidGain, match="eta"):
        pinforce.SlidingModeGains.from_values(2, 300, 200, 10, -1.0, 0.0)
