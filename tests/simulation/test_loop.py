"""The closed loop: model (1) closed by a controller against an environment, and its reference samples."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import ulps
from pinforce.control.base import ControlOutput

Q0 = np.array([0.8284, -1.1076, -0.6312])  # near the paper's start posture


def _paper_loop(robot, gains, environment=None, trajectory=None) -> pinforce.ClosedLoop:
    env = environment or pinforce.PaperForceModel([100, 100], [20, 50], 2)
    return pinforce.ClosedLoop(
        robot, pinforce.RobustTrackingController(gains), env, trajectory or pinforce.CircleArc()
    )


class Refuses(pinforce.Controller):
    """A controller that must not be asked: the loop holds a command instead."""

    def compute(self, state, ref) -> ControlOutput:
        raise AssertionError("the held command should have been used")


def test_evaluate_is_model_1(robot, paper_gains) -> None:
    """q̈ solves M q̈ + H + G = U − Jᵀ F, U from the law and F from the environment at the same state."""
    loop = _paper_loop(robot, paper_gains)
    t, v = 0.3, np.array([0.2, -0.4, 0.7])
    ev = loop.evaluate(t, Q0, v)
    ref = pinforce.CircleArc().sample(t)
    state = robot.update(Q0, v)
    U = pinforce.RobustTrackingController(paper_gains).compute(state, ref).U
    F = pinforce.PaperForceModel([100, 100], [20, 50], 2).compute_force(state.X, state.Xdot, ref)
    np.testing.assert_allclose(ev.control.U, U, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ev.F, F, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(ev.ref.Xd, ref.Xd)
    assert np.linalg.norm(F) > 1.0  # model (7) pushes everywhere: the term Jᵀ F is really there
    residual = robot.mass_matrix(Q0) @ ev.a + robot.nonlinear_effects(Q0, v) - (U - state.J.T @ F)
    np.testing.assert_allclose(residual, 0.0, atol=1e-9)


def test_a_held_command_replaces_the_controller(robot) -> None:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    loop = pinforce.ClosedLoop(robot, Refuses(), env, pinforce.CircleArc())
    v = np.array([0.1, 0.0, -0.3])
    held = ControlOutput(np.array([1.0, -2.0, 0.5]), ())
    ev = loop.evaluate(0.2, Q0, v, held)
    assert ev.control is held
    state = robot.update(Q0, v)
    expected = robot.forward_dynamics(Q0, v, held.U - state.J.T @ ev.F)
    np.testing.assert_allclose(ev.a, expected, rtol=0, atol=1e-12)


def test_dimension_mismatch_is_refused(robot, paper_gains) -> None:
    law = pinforce.RobustTrackingController(paper_gains)
    with pytest.raises(pinforce.PinforceError, match=r"the environment is 3-dimensional.*'xz' give p = 2"):
        pinforce.ClosedLoop(robot, law, pinforce.FreeSpace(3), pinforce.CircleArc())
    with pytest.raises(pinforce.PinforceError, match="the trajectory is 3-dimensional"):
        pinforce.ClosedLoop(robot, law, pinforce.FreeSpace(2), pinforce.FixedPoint([0.1, 0.2, 0.3]))


def test_the_reference_is_sampled_again_when_time_or_trajectory_changes(robot, paper_gains) -> None:
    loop = _paper_loop(robot, paper_gains)
    first = loop.reference(0.5)
    assert loop.reference(0.5) is first  # RK4's two mid-step evaluations share one sample
    np.testing.assert_array_equal(loop.reference(0.25).Xd, pinforce.CircleArc().sample(0.25).Xd)
    loop.trajectory = pinforce.FixedPoint([0.1, 0.2])
    np.testing.assert_array_equal(loop.reference(0.25).Xd, [0.1, 0.2])


def test_a_run_is_sampled_at_its_times_and_for_rk4_at_its_stages() -> None:
    from pinforce.simulation.loop import sample_run

    circle = pinforce.CircleArc()
    times = 0.25 * np.arange(5)
    (euler,) = sample_run(circle, times, 0.25, rk4=False)
    start, mid, end = sample_run(circle, times, 0.25, rk4=True)
    np.testing.assert_array_equal(euler.Xd, start.Xd)
    for k, t in enumerate(times):
        np.testing.assert_allclose(mid.Xd[k], circle.sample(t + 0.125).Xd, atol=ulps(mid.Xd[k]))
        np.testing.assert_allclose(
            end.Xd_dot[k], circle.sample(t + 0.25).Xd_dot, atol=ulps(end.Xd_dot[k], n=64)
        )
