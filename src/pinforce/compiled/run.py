"""A scenario's closed loop compiled once, then run for any numbers of its law and environment.

:class:`CompiledRun` takes a built :class:`~pinforce.scenario.build.Setup`: its robot,
the reference sampled on the run's grid, the integrator, the step and the control
period are fixed; the numbers of the law and the environment (P) and the start
state are inputs. :meth:`CompiledRun.run` returns the same :class:`Result` as
:func:`pinforce.simulate` (to rounding: tests/compiled/test_run.py), cut at the
same sample when the run diverges.
"""

from __future__ import annotations

import time

import numpy as np

from pinforce.compiled.codegen import compiled
from pinforce.compiled.forms import Form, controller_form, environment_form
from pinforce.compiled.loop import Layout, SymbolicLoop
from pinforce.compiled.symbolic import unsupported as unsupported_robot
from pinforce.control.base import Controller
from pinforce.control.lyapunov import Lyapunov
from pinforce.errors import PinforceError
from pinforce.scenario.build import Setup
from pinforce.simulation.result import COMPLETED, DIVERGED, Result
from pinforce.simulation.simulate import diverged_message, divergence, steps_of
from pinforce.world.environments.base import Environment


def unsupported(setup: Setup) -> str:
    """Why the run cannot be compiled ("" if it can): a law, a wrapper or an environment without a
    compiled form, or a joint that is not a one-axis joint."""
    if controller_form(setup.controller) is None:
        return f"the controller '{setup.controller.label}' has no compiled form"
    if environment_form(setup.environment) is None:
        return f"the environment '{setup.environment.title}' has no compiled form"
    return unsupported_robot(setup.robot)


class CompiledRun:
    """The setup's closed loop as native code (see the module); compiles at first use, then cached."""

    def __init__(self, setup: Setup) -> None:
        reason = unsupported(setup)
        if reason:
            raise PinforceError(f"cannot compile this run: {reason}")
        sim, robot = setup.scenario.simulation, setup.robot
        self.robot, self.dt, self.integrator = robot, sim.dt, sim.integrator
        self.max_joint_speed = sim.max_joint_speed
        self.steps = steps_of(sim.duration, sim.dt)
        hold_every = steps_of(sim.control_period, sim.dt, "control period") if sim.control_period else 0
        self.law: Form = controller_form(setup.controller)  # type: ignore[assignment]
        self.environment: Form = environment_form(setup.environment)  # type: ignore[assignment]
        n, p = robot.n, robot.p
        terms = tuple({"n": n, "p": p, "1": 1}[term.size] for term in setup.controller.terms)
        self.layout = Layout(
            n,
            p,
            terms,
            len(self.law.pack(setup.controller)),
            len(self.environment.pack(setup.environment)),
            sim.integrator == "rk4",
        )
        self.terms = setup.controller.terms
        self.times = np.arange(self.steps + 1) * self.dt
        trajectory = setup.loop.trajectory
        self.reference = trajectory.sample_many(self.times)
        columns = [np.zeros((self.steps + 1, 1)), self.reference.Xd, self.reference.Xd_dot]
        if self.layout.rk4:
            for shift in (0.5 * self.dt, self.dt):
                ahead = trajectory.sample_many(self.times + shift)
                columns += [ahead.Xd, ahead.Xd_dot]
        if hold_every:
            columns[0][::hold_every] = 1.0
        self.inputs = np.hstack(columns).T  # (r, samples): one column per step
        symbolic = SymbolicLoop(robot, self.law, self.environment, self.layout, self.dt, bool(hold_every))
        self.function = compiled(symbolic.run(self.steps + 1))

    def params(self, controller: Controller, environment: Environment) -> np.ndarray:
        """P: the numbers of this law and environment, of the compiled types."""
        return np.concatenate((self.law.pack(controller), self.environment.pack(environment)))

    def run(
        self,
        controller: Controller,
        environment: Environment,
        q0: np.ndarray,
        lyapunov: Lyapunov | None = None,
    ) -> Result:
        """The run from (q0, 0) with this law and environment (of the types it was compiled for)."""
        L = self.layout
        x0 = np.concatenate((q0, np.zeros(L.n + L.held)))
        start = time.perf_counter()
        recorded, states = self.function(x0, self.inputs, self.params(controller, environment))
        wall = time.perf_counter() - start
        samples, after = recorded.T, states.T
        count, status, message = self._cut(after)
        return self._result(samples[:count], count, lyapunov, status, message, wall)

    def _cut(self, after: np.ndarray) -> tuple[int, str, str]:
        """How many samples :func:`simulate` keeps, its status and its message, from the states
        after each step."""
        n, bound = self.layout.n, self.max_joint_speed
        q, v = after[: self.steps, :n], after[: self.steps, n : 2 * n]
        bad = ~(np.isfinite(q).all(axis=1) & np.isfinite(v).all(axis=1) & (np.abs(v).max(axis=1) <= bound))
        if not bad.any():
            return self.steps + 1, COMPLETED, ""
        k = int(np.argmax(bad))
        return k + 1, DIVERGED, diverged_message(k * self.dt, self.dt, divergence(q[k], v[k], bound))

    def _result(
        self,
        samples: np.ndarray,
        count: int,
        lyapunov: Lyapunov | None,
        status: str,
        message: str,
        wall: float,
    ) -> Result:
        L = self.layout
        n, p = L.n, L.p
        cuts = np.cumsum([n, n, p, p, n, p, *L.terms, 1])[:-1]
        q, v, X, Xdot, U, F, *terms, T = np.split(samples, cuts, axis=1)
        Xd, Xd_dot = self.reference.Xd[:count].copy(), self.reference.Xd_dot[:count].copy()
        recorded_terms = {
            term.name: (array[:, 0] if term.size == "1" else array)
            for term, array in zip(self.terms, terms, strict=True)
        }
        V = lyapunov.values(T[:, 0], X - Xd) if lyapunov is not None else None
        return Result(
            t=self.times[:count].copy(),
            q=q,
            v=v,
            X=X,
            Xdot=Xdot,
            Xd=Xd,
            Xd_dot=Xd_dot,
            U=U,
            F=F,
            dt=self.dt,
            integrator=self.integrator,
            terms=recorded_terms,
            V=V,
            status=status,
            message=message,
            wall_time_s=wall,
        )
