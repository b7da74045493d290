"""The stepping loop: energy of the passive arm, integrator order, the adaptive
reference, zero-order hold, divergence and Ctrl-C."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import pinforce
from pinforce.controllers.base import ControlOutput
from pinforce.result import ARRAYS, DIVERGED, INTERRUPTED

sys.path.insert(0, str(Path(__file__).resolve().parent / "data"))
import record_reference


class ZeroTorque(pinforce.Controller):
    """U = 0: the passive arm."""

    def __init__(self, n: int) -> None:
        self.zero = np.zeros(n)

    def compute(self, state, ref) -> ControlOutput:
        return ControlOutput(self.zero, self.zero, self.zero, self.zero, 0.0)


class InterruptAt(pinforce.RobustTrackingController):
    """Law (8) that simulates a Ctrl-C once time passes t_stop."""

    def __init__(self, gains, t_stop: float, trajectory) -> None:
        super().__init__(gains)
        self.t_stop, self.trajectory = t_stop, trajectory

    def compute(self, state, ref) -> ControlOutput:
        if ref.Xd[1] > self.trajectory.sample(self.t_stop).Xd[1]:
            raise KeyboardInterrupt
        return super().compute(state, ref)


def _paper_loop(robot, gains, environment=None, trajectory=None) -> pinforce.ClosedLoop:
    env = environment or pinforce.PaperForceModel([100, 100], [20, 50], 2)
    return pinforce.ClosedLoop(
        robot, pinforce.RobustTrackingController(gains), env, trajectory or pinforce.CircleArc()
    )


Q0 = np.array([0.8284, -1.1076, -0.6312])  # near the paper's start posture


def test_passive_arm_conserves_energy(robot) -> None:
    loop = pinforce.ClosedLoop(robot, ZeroTorque(3), pinforce.FreeSpace(2), pinforce.FixedPoint([0.0, 0.0]))
    q0, v0 = np.array([1.0, 0.3, -0.2]), np.array([0.5, -1.0, 2.0])
    res = pinforce.simulate(loop, q0, v0, duration=1.0, dt=1e-4)
    energy = np.array(
        [robot.kinetic_energy(q, v) + robot.potential_energy(q) for q, v in zip(res.q, res.v, strict=True)]
    )
    drift = np.abs(energy - energy[0]).max() / abs(energy[0])
    print(f"passive arm, RK4 dt=1e-4 s, 1 s: relative energy drift {drift:.2e} (E0 = {energy[0]:.4f} J)")
    assert drift < 1e-6
    assert np.ptp(res.q[:, 0]) > 0.5  # it really swung


def _difference(a: pinforce.Result, b: pinforce.Result) -> float:
    stride = round(a.dt / b.dt)
    return float(np.abs(a.q - b.q[::stride]).max())


@pytest.mark.parametrize("integrator, order", [("rk4", 4), ("euler", 1)])
def test_halving_the_step_shrinks_the_change_by_the_order(
    robot, paper_gains, integrator: str, order: int
) -> None:
    loop = _paper_loop(robot, paper_gains)
    dts = [2.5e-4, 1.25e-4, 6.25e-5]
    runs = [pinforce.simulate(loop, Q0, duration=0.3, dt=dt, integrator=integrator) for dt in dts]
    ratio = _difference(runs[0], runs[1]) / _difference(runs[1], runs[2])
    print(f"{integrator}: change ratio when halving dt {ratio:.2f} (theory {2**order})")
    assert 0.75 * 2**order < ratio < 1.3 * 2**order


def test_fixed_step_matches_the_adaptive_reference(robot, paper_gains) -> None:
    loop = _paper_loop(robot, paper_gains)
    ref = pinforce.simulate_adaptive(loop, Q0, duration=0.5, dt=5e-4)
    rk4 = pinforce.simulate(loop, Q0, duration=0.5, dt=5e-4)
    gap = np.linalg.norm(ref.X - rk4.X, axis=1).max()
    print(f"RK4 dt=5e-4 against solve_ivp(DOP853, rtol=1e-10): max |X - X_ref| = {gap:.2e} m")
    assert ref.status == "completed" and gap < 1e-7
    np.testing.assert_array_equal(ref.t, rk4.t)


def test_zero_order_hold_keeps_the_command_between_samples(robot, paper_gains) -> None:
    loop = _paper_loop(robot, paper_gains)
    held = pinforce.simulate(loop, Q0, duration=0.2, dt=5e-4, control_period=1e-3)
    assert held.status == "completed"
    blocks = held.U[:400].reshape(200, 2, 3)
    np.testing.assert_array_equal(blocks, np.repeat(blocks[:, :1], 2, axis=1))
    continuous = pinforce.simulate(loop, Q0, duration=0.2, dt=5e-4)
    gap = np.abs(held.U - continuous.U).max()
    assert 1e-4 < gap < 5.0  # a 1 kHz law differs a little from the continuous one


def test_a_slow_control_rate_destabilises_the_papers_damping(robot, paper_gains) -> None:
    """At 500 Hz the sampled task damping Kv exceeds its discrete stability limit (docs/convergence.md)."""
    loop = _paper_loop(robot, paper_gains)
    assert pinforce.simulate(loop, Q0, duration=0.2, dt=5e-4, control_period=2e-3).status == DIVERGED


def test_control_period_must_be_a_multiple_of_dt(robot, paper_gains) -> None:
    with pytest.raises(pinforce.PinforceError, match="whole number of steps"):
        pinforce.simulate(_paper_loop(robot, paper_gains), Q0, duration=0.2, dt=5e-4, control_period=7e-4)


def test_divergence_stops_the_run_and_keeps_the_samples(robot, paper_gains) -> None:
    res = pinforce.simulate(_paper_loop(robot, paper_gains), Q0, duration=1.0, dt=4e-3)
    assert res.status == DIVERGED
    assert "diverged at t = " in res.message
    assert 0 < len(res.t) < 251 and np.all(np.isfinite(res.q))


def test_ctrl_c_keeps_what_was_recorded(robot, paper_gains) -> None:
    circle = pinforce.CircleArc()
    loop = pinforce.ClosedLoop(robot, InterruptAt(paper_gains, 0.3, circle), pinforce.FreeSpace(2), circle)
    res = pinforce.simulate(loop, Q0, duration=1.0, dt=1e-3)
    assert res.status == INTERRUPTED
    assert 0.25 < res.t[-1] < 0.31 and len(res.t) == len(res.q) == len(res.U)


def test_dimension_mismatch_is_refused(robot, paper_gains) -> None:
    with pytest.raises(pinforce.PinforceError, match="3-dimensional"):
        pinforce.ClosedLoop(
            robot, pinforce.RobustTrackingController(paper_gains), pinforce.FreeSpace(3), pinforce.CircleArc()
        )


REFERENCE = Path(__file__).resolve().parent / "data" / "reference_runs.npz"


@pytest.mark.parametrize("label", [run[0] for run in record_reference.RUNS])
def test_the_loop_reproduces_the_recorded_reference_runs(label: str) -> None:
    """The paper scenario gives the run recorded before the loop was optimised (issue 6), to ~1e-12."""
    _, environment, integrator, period, duration = next(r for r in record_reference.RUNS if r[0] == label)
    result = record_reference.run(environment, integrator, period, duration)
    assert result.status == "completed"
    with np.load(REFERENCE) as ref:
        stride = int(ref["stride"])
        for name in ARRAYS:
            expected, got = ref[f"{label}/{name}"], getattr(result, name)[::stride]
            scale = max(1.0, float(np.abs(expected).max()))
            np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-12 * scale, err_msg=name)


def test_the_reference_is_sampled_again_when_time_or_trajectory_changes(robot, paper_gains) -> None:
    loop = _paper_loop(robot, paper_gains)
    first = loop.reference(0.5)
    assert loop.reference(0.5) is first  # RK4's two mid-step evaluations share one sample
    np.testing.assert_array_equal(loop.reference(0.25).Xd, pinforce.CircleArc().sample(0.25).Xd)
    loop.trajectory = pinforce.FixedPoint([0.1, 0.2])
    np.testing.assert_array_equal(loop.reference(0.25).Xd, [0.1, 0.2])
