"""Running the closed loop: the adaptive reference, zero-order hold, divergence, Ctrl-C and bad arguments."""

from __future__ import annotations

import re

import numpy as np
import pytest

import pinforce
from helpers import PAPER, ulps
from pinforce.control.base import ControlOutput
from pinforce.simulation.integrators import STEPPERS
from pinforce.simulation.loop import sample_run
from pinforce.simulation.result import ARRAYS, COMPLETED, DIVERGED, INTERRUPTED
from pinforce.simulation.simulate import steps_of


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


def test_speeds_within_the_bound_are_not_divergence_however_large_their_norm(robot, paper_gains) -> None:
    """The loop's first test bounds |q̇|; a run whose speeds stay under the bound while |q̇| passes it
    completes, and one whose fastest joint passes it stops, at the step it does."""
    loop = _paper_loop(robot, paper_gains)
    free = pinforce.simulate(loop, Q0, duration=0.3, dt=5e-4)
    fastest, norm = np.abs(free.v).max(axis=1), np.linalg.norm(free.v, axis=1)
    bound = 0.5 * (fastest.max() + norm.max())
    assert fastest.max() < bound < norm.max()  # |q̇| passes the bound, no joint does
    assert pinforce.simulate(loop, Q0, duration=0.3, dt=5e-4, max_joint_speed=bound).status == COMPLETED
    bound = 0.99 * fastest.max()
    stopped = pinforce.simulate(loop, Q0, duration=0.3, dt=5e-4, max_joint_speed=bound)
    first = int(np.argmax(fastest > bound))
    assert stopped.status == DIVERGED and "beyond the bound" in stopped.message
    assert len(stopped.t) == first  # the samples before the step that passed it
    np.testing.assert_array_equal(stopped.q, free.q[:first])


@pytest.mark.filterwarnings("error")  # and says so in its message alone, no numpy warning
@pytest.mark.parametrize(("position", "speed"), [(np.inf, 0.0), (-np.inf, 0.1), (np.nan, 0.0)])
def test_a_non_finite_position_is_divergence_even_at_rest(
    robot, paper_gains, monkeypatch: pytest.MonkeyPatch, position: float, speed: float
) -> None:
    """A step that leaves q non-finite and q̇ finite, even zero, stops the run."""

    def broken(loop, t, q, v, h, first, held, ahead):
        return np.full_like(q, position), np.full_like(v, speed)

    monkeypatch.setitem(STEPPERS, "rk4", broken)
    res = pinforce.simulate(_paper_loop(robot, paper_gains), Q0, duration=0.1, dt=5e-4)
    assert res.status == DIVERGED and "non-finite" in res.message and len(res.t) == 1


def test_ctrl_c_keeps_what_was_recorded(robot, paper_gains) -> None:
    circle = pinforce.CircleArc()
    loop = pinforce.ClosedLoop(robot, InterruptAt(paper_gains, 0.3, circle), pinforce.FreeSpace(2), circle)
    res = pinforce.simulate(loop, Q0, duration=1.0, dt=1e-3)
    assert res.status == INTERRUPTED
    assert 0.25 < res.t[-1] < 0.31 and len(res.t) == len(res.q) == len(res.U)


def test_every_step_is_recorded_with_the_laws_terms_and_V(robot, paper_gains) -> None:
    loop = _paper_loop(robot, paper_gains)
    lyapunov = loop.controller.lyapunov(loop.environment)
    res = pinforce.simulate(loop, Q0, duration=0.1, dt=5e-4, lyapunov=lyapunov)
    assert res.status == COMPLETED and res.message == "" and res.integrator == "rk4"
    assert res.steps == 200 and len(res.t) == 201
    np.testing.assert_allclose(res.t, 5e-4 * np.arange(201), rtol=0, atol=ulps(res.t))
    for name in ARRAYS:
        assert len(getattr(res, name)) == 201, name
    assert list(res.terms) == ["U_pd", "U_robust", "sigma"]
    np.testing.assert_allclose(res.U, res.terms["U_pd"] + res.terms["U_robust"] + _gravity(robot, res.q))
    assert res.V is not None and res.V.shape == (201,) and np.all(np.isfinite(res.V))
    assert pinforce.simulate(loop, Q0, duration=0.1, dt=5e-4).V is None  # V only when asked


def _gravity(robot, q: np.ndarray) -> np.ndarray:
    return np.array([robot.gravity(x) for x in q])


def test_the_adaptive_reference_records_the_same_grid_and_terms(robot, paper_gains) -> None:
    loop = _paper_loop(robot, paper_gains)
    ref = pinforce.simulate_adaptive(loop, Q0, duration=0.05, dt=5e-4)
    assert ref.integrator == "solve_ivp:DOP853" and len(ref.t) == 101
    assert list(ref.terms) == ["U_pd", "U_robust", "sigma"] and ref.V is None


@pytest.mark.parametrize(
    ("duration", "dt", "message"),
    [
        (0.2, 0.0, "time step dt must be a positive number, got 0.0"),
        (0.2, float("nan"), "time step dt must be a positive number"),
        (-1.0, 1e-3, "duration must be a positive number of seconds, got -1.0"),
        (0.1, 3e-4, "duration 0.1 s is not a whole number of steps of dt = 0.0003 s"),
    ],
)
def test_duration_and_step_are_checked(duration: float, dt: float, message: str) -> None:
    with pytest.raises(pinforce.PinforceError, match=re.escape(message)):
        steps_of(duration, dt)


def test_steps_of_counts_whole_steps() -> None:
    assert steps_of(1.5, 5e-4) == 3000
    assert steps_of(1e-3, 5e-4, "control period") == 2


def test_unknown_integrator_and_wrong_start_state_are_refused(robot, paper_gains) -> None:
    loop = _paper_loop(robot, paper_gains)
    with pytest.raises(
        pinforce.PinforceError, match="unknown integrator 'leapfrog'; choose one of rk4, euler"
    ):
        pinforce.simulate(loop, Q0, duration=0.1, integrator="leapfrog")
    with pytest.raises(pinforce.PinforceError, match=r"start state has shapes \(2,\), \(3,\)"):
        pinforce.simulate(loop, Q0[:2], duration=0.1)


def test_progress_is_reported_a_hundred_times_and_ends_at_the_last_step() -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.5}))
    calls: list[tuple[int, int]] = []
    report = lambda done, steps: calls.append((done, steps))  # noqa: E731
    result = pinforce.run_simulation(setup, progress=report, backend="python")
    assert len(calls) == 101 and calls[-1] == (result.steps, result.steps) == (1000, 1000)
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)
    calls.clear()  # compiled: one native call, reported done once it returns
    pinforce.run_simulation(setup, progress=report)
    assert calls == [(1000, 1000)]


def _by_the_seams(loop, q, v, dt: float, steps: int, integrator: str, hold_every: int = 0) -> list:
    """The run :func:`simulate` records, step by step through ClosedLoop.evaluate and the steppers."""
    step = STEPPERS[integrator]
    times = np.arange(steps + 1) * dt
    grid, *stages = sample_run(loop.trajectory, times, dt, integrator == "rk4")
    rows, held = [], None
    for k in range(steps + 1):
        if hold_every and k % hold_every == 0:
            held = None
        ev = loop.evaluate(times[k], q, v, held, grid.at(k))
        if hold_every and held is None:
            held = ev.control
        rows.append((q, v, ev.state.X, ev.state.Xdot, ev.control.U, ev.F, *ev.control.terms))
        if k < steps:
            ahead = (stages[0].at(k), stages[1].at(k)) if stages else None
            q, v = step(loop, times[k], q, v, dt, ev, held, ahead)
    return rows


@pytest.mark.parametrize(("integrator", "hold_every"), [("euler", 0), ("rk4", 0), ("euler", 2), ("rk4", 2)])
def test_the_loop_is_the_seams_bit_for_bit(integrator: str, hold_every: int) -> None:
    """simulate() writes ClosedLoop.evaluate and semi-implicit Euler out: the same numbers, to the bit
    (the paper scenario, in contact with its wall)."""
    setup = pinforce.build(pinforce.load_scenario(PAPER))
    dt, steps = 5e-4, 80
    period = hold_every * dt if hold_every else None
    res = pinforce.simulate(
        setup.loop, setup.q0, duration=steps * dt, dt=dt, integrator=integrator, control_period=period
    )
    assert res.status == COMPLETED and np.abs(res.F).max() > 1.0  # pressed into the wall
    expected = _by_the_seams(setup.loop, setup.q0.copy(), np.zeros(3), dt, steps, integrator, hold_every)
    got = zip(res.q, res.v, res.X, res.Xdot, res.U, res.F, *res.terms.values(), strict=True)
    for k, (want, have) in enumerate(zip(expected, got, strict=True)):
        for name, a, b in zip(("q", "v", "X", "Xdot", "U", "F", *res.terms), want, have, strict=True):
            np.testing.assert_array_equal(b, a, err_msg=f"{name} at sample {k}")


def test_a_recorder_with_its_own_write_is_given_every_evaluation(monkeypatch) -> None:
    """The loop writes Recorder.write out, but a recorder whose write is another gets each sample."""
    import importlib

    from pinforce.simulation.recorder import Recorder

    module = importlib.import_module("pinforce.simulation.simulate")

    setup = pinforce.build(pinforce.load_scenario(PAPER))
    seen: list[float] = []

    class Counting(Recorder):
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            self.write = self._counted  # type: ignore[method-assign]

        def _counted(self, q, v, ev) -> None:
            seen.append(float(ev.a[0]))
            Recorder.write(self, q, v, ev)

    plain = pinforce.simulate(setup.loop, setup.q0, duration=0.02, dt=5e-4, integrator="euler")
    monkeypatch.setattr(module, "Recorder", Counting)
    counted = pinforce.simulate(setup.loop, setup.q0, duration=0.02, dt=5e-4, integrator="euler")
    assert len(seen) == 41
    for name in ("q", "v", "X", "Xdot", "U", "F"):
        np.testing.assert_array_equal(getattr(counted, name), getattr(plain, name), err_msg=name)


class CommandAfter(pinforce.RobustTrackingController):
    """Law (8) for its first ``good`` evaluations, then ``value`` on every joint; with ``svd``, it takes
    the SVD of J first, which raises on a NaN state as a user's law may."""

    def __init__(self, gains, good: int, value: float, svd: bool = False) -> None:
        super().__init__(gains)
        self.good, self.value, self.svd, self.calls = good, value, svd, 0

    def compute(self, state, ref) -> ControlOutput:
        self.calls += 1
        if self.svd:
            np.linalg.svd(state.J)
        out = super().compute(state, ref)
        return out if self.calls <= self.good else out._replace(U=np.full_like(out.U, self.value))


@pytest.mark.filterwarnings("error")  # no numpy warning either, for the overflow of 1e308 squared
@pytest.mark.parametrize("value", [np.nan, np.inf, -1e308, 1e200])
@pytest.mark.parametrize(("integrator", "good", "stage"), [("euler", 7, 0), ("rk4", 28, 0), ("rk4", 29, 1)])
def test_a_command_that_is_no_number_is_divergence_named_with_its_time(
    robot, paper_gains, integrator: str, good: int, stage: int, value: float
) -> None:
    """NaN, inf or a huge U from the law, at a step's first evaluation (sample k dropped) or in an RK4
    stage (sample k kept): the run diverges there, naming the command, its samples before it whole."""
    circle = pinforce.CircleArc()
    law = CommandAfter(paper_gains, good, value, svd=True)
    loop = pinforce.ClosedLoop(robot, law, pinforce.PaperForceModel([100, 100], [20, 50], 2), circle)
    res = pinforce.simulate(loop, Q0, duration=0.1, dt=5e-4, integrator=integrator)
    what = "huge" if np.isfinite(value) else "not finite"
    assert res.status == DIVERGED and f"the law's command{' at' if stage else ''}" in res.message
    assert what in res.message and f"{value:.3g}" in res.message, res.message
    assert f"{7 * 5e-4:.4f} s" in res.message and len(res.t) == 7 + stage
    assert all(np.all(np.isfinite(getattr(res, name))) for name in ("q", "v", "U", "X", "F"))


def test_a_laws_own_error_is_raised_not_taken_for_divergence(robot, paper_gains) -> None:
    class Broken(pinforce.RobustTrackingController):
        def compute(self, state, ref) -> ControlOutput:
            raise ZeroDivisionError("the law's own bug")

    loop = _paper_loop(robot, paper_gains)
    loop.controller = Broken(paper_gains)
    for integrator in ("euler", "rk4"):
        with pytest.raises(ZeroDivisionError, match="the law's own bug"):
            pinforce.simulate(loop, Q0, duration=0.01, dt=5e-4, integrator=integrator)
