"""The linearised closed loop and its stable steps, against independent derivations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from helpers import PAPER, PLANAR3
from pinforce import Robot
from pinforce.control.base import ControlOutput
from pinforce.control.pd import PDController
from pinforce.scenario.build import build
from pinforce.scenario.load import load_scenario
from pinforce.simulation.loop import ClosedLoop
from pinforce.simulation.simulate import simulate
from pinforce.simulation.stability import (
    Linearisation,
    is_stable,
    largest_hold,
    largest_step,
    linearise,
    period_map,
    reference_states,
    step_maps,
    transient_states,
)
from pinforce.world.environments.free_space import FreeSpace
from pinforce.world.trajectories.point import FixedPoint

Kp, Kv = np.diag([300.0, 500.0]), np.diag([200.0, 350.0])
RK4_REAL_LIMIT = 2.785293563405282  # |R(z)| = 1 for real z < 0 (the classical value 2.7853)


@pytest.fixture(scope="module")
def regulation() -> tuple[ClosedLoop, np.ndarray]:
    """PD regulation of planar3 to the tip's own position at a posture: e = ė = 0 there."""
    robot = Robot.from_urdf(PLANAR3, "tip", "xz")
    q = np.array([0.4, -0.9, 0.6])
    target = FixedPoint(robot.position(q))
    return ClosedLoop(robot, PDController(Kp, Kv, 2), FreeSpace(2), target), q


def test_the_linearisation_is_the_textbook_one_at_rest(regulation: tuple[ClosedLoop, np.ndarray]) -> None:
    """At rest on the reference, U = Jᵀ(Kp e + Kv ė) + G gives A = [[0, I], [−M⁻¹JᵀKpJ, −M⁻¹JᵀKvJ]]."""
    loop, q = regulation
    robot = loop.robot
    lin = linearise(loop, 0.0, q, np.zeros(3))
    J, M_inv = robot.jacobian(q), np.linalg.inv(robot.mass_matrix(q))
    expected = np.block([[np.zeros((3, 3)), np.eye(3)], [-M_inv @ J.T @ Kp @ J, -M_inv @ J.T @ Kv @ J]])
    np.testing.assert_allclose(lin.A, expected, atol=1e-5 * np.abs(expected).max())


def test_the_arm_part_is_pinocchios_aba_derivatives(regulation: tuple[ClosedLoop, np.ndarray]) -> None:
    """A_p at a moving state against ``pin.computeABADerivatives`` at the held command."""
    loop, q = regulation
    robot = loop.robot
    v = np.array([0.7, -1.1, 0.4])
    lin = linearise(loop, 0.0, q, v)
    U = loop.controller.compute(robot.update(q, v), loop.reference(0.0)).U
    data = robot.model.createData()
    pin.computeABADerivatives(robot.model, data, q, v, U)
    np.testing.assert_allclose(lin.A_p[3:, :3], data.ddq_dq, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(lin.A_p[3:, 3:], data.ddq_dv, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(lin.B[3:], np.linalg.inv(robot.mass_matrix(q)), rtol=1e-9)


def _oscillator(stiffness: float, damping: float, mass: float = 1.0) -> Linearisation:
    """m ẍ = U, U = −k x − c ẋ: one joint, the law in K."""
    A_p = np.array([[0.0, 1.0], [0.0, 0.0]])
    return Linearisation(0.0, A_p, np.array([[0.0], [1.0 / mass]]), np.array([[-stiffness, -damping]]))


def test_rk4s_limit_on_a_fast_real_mode_is_its_stability_interval() -> None:
    """Overdamped: the fast mode λ ≈ −c/m sets h_max = 2.785/|λ|."""
    lin = _oscillator(1.0, 1000.0)
    lam = abs(lin.fastest())
    assert largest_step(lin, "rk4", upper=1.0) * lam == pytest.approx(RK4_REAL_LIMIT, rel=0.011)


def test_semi_implicit_euler_holds_an_undamped_oscillator_up_to_h_omega_2() -> None:
    """Symplectic Euler on ẍ = −ω²x is stable for h ω < 2 (its map has trace 2 − h²ω²)."""
    omega = 50.0
    lin = _oscillator(omega**2, 0.0)
    assert largest_step(lin, "euler", upper=1.0) * omega == pytest.approx(2.0, rel=0.011)


def test_the_maps_are_the_integrators_on_a_linear_system() -> None:
    """Φ and Ψ against stepping δẋ = A δx + B U by hand with the same formulas as the integrators."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 4))
    A[:2] = np.hstack((np.zeros((2, 2)), np.eye(2)))
    B = np.vstack((np.zeros((2, 2)), rng.normal(size=(2, 2))))
    x, U, h = rng.normal(size=4), rng.normal(size=2), 0.01

    def f(y: np.ndarray) -> np.ndarray:
        return A @ y + B @ U

    k1 = f(x)
    k2 = f(x + h / 2 * k1)
    k3 = f(x + h / 2 * k2)
    k4 = f(x + h * k3)
    Phi, Psi = step_maps(A, B, h, "rk4")
    np.testing.assert_allclose(Phi @ x + Psi @ U, x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), rtol=1e-12)
    v_next = x[2:] + h * f(x)[2:]
    Phi, Psi = step_maps(A, B, h, "euler")
    np.testing.assert_allclose(Phi @ x + Psi @ U, np.concatenate((x[:2] + h * v_next, v_next)), rtol=1e-12)


def test_a_held_command_is_the_continuous_law_when_held_for_one_evaluation() -> None:
    """Euler evaluates the law once per step: holding it for one step changes nothing."""
    lin = _oscillator(400.0, 30.0)
    np.testing.assert_allclose(
        period_map(lin, 1e-3, "euler", 1), period_map(lin, 1e-3, "euler", 0), rtol=1e-12
    )


def test_a_longer_hold_is_less_stable_and_the_search_finds_its_edge() -> None:
    lin = _oscillator(400.0, 30.0)
    m = largest_hold(lin, 1e-3, "rk4", upper=1000)
    assert 1 < m < 1000
    assert is_stable(lin, 1e-3, "rk4", m) and not is_stable(lin, 1e-3, "rk4", m + 1)


def test_a_delayed_measurement_is_the_hold_acting_on_a_state_periods_old() -> None:
    """δx⁺ = P δx + G K δx₋d, stepped by hand over a few periods, against the map of (δx, …, δx₋d)."""
    lin, h, m, d = _oscillator(400.0, 30.0), 1e-3, 3, 2
    plain = period_map(lin, h, "rk4", m)
    Phi, Psi = step_maps(lin.A_p, lin.B, h, "rk4")
    P, G = np.linalg.matrix_power(Phi, m), sum(np.linalg.matrix_power(Phi, j) @ Psi for j in range(m))
    np.testing.assert_allclose(plain, P + G @ lin.K, rtol=1e-12)
    history = [np.array([0.01, -0.2]), np.array([0.02, 0.1]), np.array([-0.01, 0.3])]  # x₋₂, x₋₁, x₀
    z = np.concatenate(history[::-1])
    for _ in range(4):
        history.append(P @ history[-1] + G @ lin.K @ history[-1 - d])
        z = period_map(lin, h, "rk4", m, d) @ z
    np.testing.assert_allclose(z, np.concatenate(history[-1 : -d - 2 : -1]), rtol=1e-12)


def test_a_delay_shortens_the_longest_stable_hold() -> None:
    lin = _oscillator(400.0, 30.0)
    held = [largest_hold(lin, 1e-3, "rk4", upper=1000, delay=d) for d in (0, 1, 2)]
    assert held[0] > held[1] > held[2] >= 1


def test_a_physically_unstable_mode_does_not_count_against_the_step() -> None:
    """Negative stiffness: the loop itself grows, at every step; the limit is still the fast mode's."""
    lin = _oscillator(-4.0, 1000.0)
    assert lin.growth() > 0.0
    assert largest_step(lin, "rk4", upper=1.0) * abs(lin.fastest()) == pytest.approx(
        RK4_REAL_LIMIT, rel=0.011
    )


def test_a_fixed_point_is_linearised_at_the_start_and_the_end(
    regulation: tuple[ClosedLoop, np.ndarray],
) -> None:
    loop, q = regulation
    assert [t for t, _, _ in reference_states(loop, q, 1.0, 4)] == [0.0, 1.0]


def test_the_reference_states_follow_the_pressed_reference_and_its_speed() -> None:
    setup = build(load_scenario(PAPER, overrides={"simulation.duration": 3.0}), allow_unstable=True)
    states = reference_states(setup.loop, setup.q0, 3.0, 4)
    assert [t for t, _, _ in states] == [0.0, 0.25, 0.5, 0.75, 1.0, 3.0]  # the motion, then the hold
    for t, q, v in states:
        ref = setup.loop.reference(t)
        np.testing.assert_allclose(setup.robot.position(q), ref.Xd, atol=1e-8)
        np.testing.assert_allclose(setup.robot.jacobian(q) @ v, ref.Xd_dot, atol=1e-9)


class _Interrupted(PDController):
    """The PD law, and Ctrl-C at its ``after``-th evaluation."""

    def __init__(self, after: int) -> None:
        super().__init__(Kp, Kv, 2)
        self.calls, self.after = 0, after

    def compute(self, state, ref) -> ControlOutput:  # type: ignore[no-untyped-def]
        self.calls += 1
        if self.calls == self.after:
            raise KeyboardInterrupt
        return super().compute(state, ref)


def test_the_transient_is_the_loop_simulated_from_rest_at_the_start(
    regulation: tuple[ClosedLoop, np.ndarray],
) -> None:
    """From a start 0.2 rad off the target the states are the simulation's own, at the step
    a quarter of the start's limit; at rest on the target they stay there."""
    loop, q = regulation
    start = q + np.array([0.2, 0.0, 0.0])
    states = transient_states(loop, start, 0.05, 5, max_step=1.0)
    limit = largest_step(linearise(loop, 0.0, start, np.zeros(3)), "rk4", upper=0.05)
    steps = int(np.ceil(0.05 / (0.25 * limit)))
    run = simulate(loop, start, duration=0.05, dt=0.05 / steps, integrator="rk4")
    assert len(states) == 6 and states[0][0] == 0.0 and states[-1][0] == pytest.approx(0.05)
    for t, q_t, v_t in states:
        k = round(t / run.dt)
        np.testing.assert_array_equal(q_t, run.q[k])
        np.testing.assert_array_equal(v_t, run.v[k])
    assert np.abs(states[-1][2]).max() > 0.1  # it moved
    for _, q_t, v_t in transient_states(loop, q, 0.05, 5, max_step=1.0):
        np.testing.assert_allclose(q_t, q, atol=1e-9)
        np.testing.assert_allclose(v_t, 0.0, atol=1e-8)


def test_the_transients_step_is_at_most_the_runs(
    regulation: tuple[ClosedLoop, np.ndarray], monkeypatch: pytest.MonkeyPatch
) -> None:
    import pinforce.simulation.stability as stability

    loop, q = regulation
    steps: list[float] = []

    def spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        steps.append(kwargs["dt"])
        return simulate(*args, **kwargs)

    monkeypatch.setattr(stability, "simulate", spy)
    assert len(transient_states(loop, q, 0.05, 5, max_step=1e-4)) == 6
    assert steps == [pytest.approx(1e-4)]


def test_ctrl_c_in_the_transient_is_not_swallowed(regulation: tuple[ClosedLoop, np.ndarray]) -> None:
    """simulate() returns an interrupted run on Ctrl-C; the preflight raises it on, before any run."""
    loop, q = regulation
    interrupted = ClosedLoop(loop.robot, _Interrupted(after=200), loop.environment, loop.trajectory)
    with pytest.raises(KeyboardInterrupt):
        transient_states(interrupted, q, 0.05, 5, max_step=1.0)
