"""The closed loop: model (1) closed by a controller, against an environment, as an ODE right-hand side.

The closed-loop ODE is x = (q, q̇), ẋ = (q̇, q̈) with

    q̈ = ABA(q, q̇, U − Jᵀ F),   U from the controller,   F from the environment.

A command U that is not finite, or beyond :data:`COMMAND_BOUND`, is no command: a run
that meets one has diverged. The test, |U|² ≤ bound², is false on a NaN and on an
overflow alike; a run makes it only once its state has diverged (a NaN or a huge U
always makes it so within the step), with :class:`CheckedLoop` for the integrator's
stages, so that a step costs nothing more.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from pinforce.control.base import Controller, ControlOutput
from pinforce.errors import PinforceError
from pinforce.ops import mul_t
from pinforce.robot.model import KinematicState, Robot
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference, Samples, Trajectory

_new = tuple.__new__  # a NamedTuple from a tuple, without the Python-level __new__ (half the cost)

COMMAND_BOUND = 1e150  # [N·m]: no actuator's; past it |U|² overflows and the step computes nothing
COMMAND_BOUND2 = COMMAND_BOUND * COMMAND_BOUND


class NonFiniteCommand(PinforceError):
    """The law's command at t [s] is not finite or is beyond :data:`COMMAND_BOUND`: the run diverged."""

    def __init__(self, t: float, U: np.ndarray) -> None:
        super().__init__(f"the law's command at t = {t:.4f} s is {describe_command(U)}")
        self.t = t


def describe_command(U: np.ndarray) -> str:
    """What is wrong with a command (n,) [N·m] that fails |U| ≤ :data:`COMMAND_BOUND`."""
    shown = "[" + ", ".join(f"{u:.3g}" for u in np.asarray(U, dtype=float)) + "] N·m"
    if not np.all(np.isfinite(U)):
        return f"not finite, U = {shown}"
    return f"huge, U = {shown}, beyond {COMMAND_BOUND:g} N·m"


def is_command(U: np.ndarray) -> bool:
    """Whether |U| ≤ :data:`COMMAND_BOUND`: False on a NaN, an inf or an |U|² that overflows."""
    with np.errstate(over="ignore"):  # a 1e308 overflows |U|²: that is what is tested
        return bool(U.dot(U) <= COMMAND_BOUND2)


def check_command(t: float, U: np.ndarray) -> None:
    """:class:`NonFiniteCommand` unless :func:`is_command`."""
    if not is_command(U):
        raise NonFiniteCommand(t, U)


def sample_run(trajectory: Trajectory, times: np.ndarray, dt: float, rk4: bool) -> list[Samples]:
    """The reference at a run's times (N,) [s]; for RK4 also at t + h/2 and t + h, where its
    stages evaluate the loop (the last sample of those is past the run, and unused)."""
    if not rk4:
        return [trajectory.sample_many(times)]
    # one call for the three grids: a trajectory's fixed cost per call is most of it on a short run
    n = len(times)
    every = trajectory.sample_many(np.concatenate((times, times + 0.5 * dt, times + dt)))
    return [
        Samples._make(None if field is None else field[i * n : (i + 1) * n] for field in every)
        for i in range(3)
    ]


class Evaluation(NamedTuple):
    """One evaluation of the closed loop at (t, q, q̇)."""

    a: np.ndarray  # q̈ (n,) [rad/s²]
    state: KinematicState
    ref: Reference
    control: ControlOutput
    F: np.ndarray  # (p,) [N]


class ClosedLoop:
    """Robot (1) + controller + environment + reference, evaluated as an ODE right-hand side."""

    def __init__(
        self, robot: Robot, controller: Controller, environment: Environment, trajectory: Trajectory
    ) -> None:
        for what, p in (("environment", environment.p), ("trajectory", trajectory.p)):
            if p != robot.p:
                raise PinforceError(
                    f"the {what} is {p}-dimensional but the robot's task axes "
                    f"'{robot.task_axes}' give p = {robot.p}"
                )
        if robot.r and trajectory.sample(0.0).R_d is None:
            raise PinforceError(
                f"the robot's task holds the tool's rotation ('{robot.rotation_axes}') but the trajectory "
                "has no orientation; give it one ([trajectory.orientation], or wrap it in Oriented)"
            )
        self.robot = robot
        self.controller = controller
        self.environment = environment
        self.trajectory = trajectory
        self._sampled_at = math.nan  # the last sample of the reference, reused at the same t
        self._sampled_from: Trajectory | None = None
        self._sample: Reference | None = None

    def reference(self, t: float) -> Reference:
        """The trajectory's sample at t; RK4's two mid-step evaluations share one."""
        if self._sample is None or t != self._sampled_at or self._sampled_from is not self.trajectory:
            self._sample = self.trajectory.sample(t)
            self._sampled_at, self._sampled_from = t, self.trajectory
        return self._sample

    def evaluate(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        held: ControlOutput | None = None,
        ref: Reference | None = None,
    ) -> Evaluation:
        """q̈ of model (1), q̈ = ABA(q, q̇, U − Jᵀ F), with U from the controller or the held command;
        ``ref`` is the reference at t if the caller has it (sampled ahead, :meth:`Trajectory.sample_many`)."""
        state = self.robot.update(q, v)
        if ref is None:
            ref = self.reference(t)
        control = self.controller.compute(state, ref) if held is None else held
        F = self.environment.compute_force(state.X, state.Xdot, ref)
        a = self.robot.forward_dynamics(q, v, control.U - mul_t(state.J, F))  # U − Jᵀ F
        return _new(Evaluation, (a, state, ref, control, F))


class CheckedLoop(ClosedLoop):
    """The same loop, each evaluation's command checked (:func:`check_command`): what a diverged
    step is evaluated again with, to find the stage whose command broke it."""

    def __init__(self, loop: ClosedLoop) -> None:
        self.__dict__.update(vars(loop))

    def evaluate(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        held: ControlOutput | None = None,
        ref: Reference | None = None,
    ) -> Evaluation:
        """:meth:`ClosedLoop.evaluate`; :class:`NonFiniteCommand` if the command is no command."""
        evaluation = super().evaluate(t, q, v, held, ref)
        check_command(t, evaluation.control.U)
        return evaluation
