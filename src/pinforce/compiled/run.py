"""A closed loop compiled once, then run for any numbers of its law and environment.

:class:`CompiledRun` takes a :class:`~pinforce.simulation.loop.ClosedLoop` (or a built
scenario, :meth:`CompiledRun.from_setup`): its robot, the reference sampled on the
run's grid, the integrator, the step and the control period are fixed; the numbers
of the law and the environment (P) and the start state are inputs.
:meth:`CompiledRun.run` returns the same :class:`Result` as :func:`pinforce.simulate`
(to rounding: tests/compiled/test_run.py), cut at the same sample when the run diverges.
"""

from __future__ import annotations

import copy
import time

import numpy as np

from pinforce.compiled.codegen import compiled
from pinforce.compiled.loop import Layout, SymbolicLoop, flat_reference, flat_sample
from pinforce.compiled.symbolic import unsupported as unsupported_robot
from pinforce.compiled.traced import Packing, agrees, check_state, untouched
from pinforce.control.base import Controller
from pinforce.control.lyapunov import Lyapunov
from pinforce.errors import PinforceError
from pinforce.parameters import generators, states
from pinforce.scenario.build import Setup
from pinforce.simulation.integrators import INTEGRATORS
from pinforce.simulation.loop import ClosedLoop, sample_run
from pinforce.simulation.recorder import Recorder
from pinforce.simulation.result import COMPLETED, DIVERGED, Result
from pinforce.simulation.simulate import diverged_message, divergence, steps_of
from pinforce.world.environments.base import Environment


def unsupported(loop: ClosedLoop) -> str:
    """Why the loop cannot be compiled ("" if it can): a joint that is not a one-axis joint, or a
    law or environment whose code does not run on CasADi symbols or gives other values there than
    on numbers (:func:`trace`)."""
    reason = unsupported_robot(loop.robot)
    if reason:
        return reason
    try:
        trace(loop, Layout(loop.robot.n, loop.robot.p, (), 0, 0, False), 1e-3, False).evaluation()
    except PinforceError as exc:
        return str(exc)
    return ""


def packings(loop: ClosedLoop) -> tuple[Packing, Packing]:
    """Where the parameters of the loop's law and environment lie in P."""
    return Packing.of(loop.controller.parameters()), Packing.of(loop.environment.parameters())


def trace(loop: ClosedLoop, layout: Layout, dt: float, hold: bool) -> SymbolicLoop:
    """The loop on symbols, its law and environment checked at a test state: a
    :class:`PinforceError` naming the part whose code does not run on symbols, or gives there other
    q̈, U or F than on numbers (``float()`` of a symbol is NaN in CasADi, silently: this is where such
    a law is caught)."""
    law, environment = packings(loop)
    start = {name: np.array(value, dtype=float) for name, value in states(loop.controller).items()}
    discrete = Packing.of(start)
    layout = layout._replace(
        law_params=law.size,
        environment_params=environment.size,
        discrete=discrete.size,
        pose=bool(loop.robot.r),
    )
    symbolic = SymbolicLoop(
        loop.robot, loop.controller, loop.environment, (law, environment), layout, dt, hold, discrete
    )
    evaluation = symbolic.evaluation()
    q, v = check_state(loop.robot)
    ref = loop.trajectory.sample(0.1)
    drawn = {path: copy.deepcopy(g) for path, g in generators(loop.controller).items()}
    with untouched(loop.controller):  # the law's states and random generators, which the call moves
        expected = loop.evaluate(0.1, q, v, None, ref)
    w = np.concatenate(
        [np.zeros(0)] + [drawn[c.path].standard_normal(c.size) for c in symbolic.evaluation_draws]
    )
    P = np.concatenate(
        (
            law.pack(loop.controller.parameters(), "law"),
            environment.pack(loop.environment.parameters(), "environment"),
        )
    )
    d = discrete.pack(start, "law's state")
    r = flat_sample(ref)
    a, U, F = (np.array(x).ravel() for x in evaluation(q, v, r, P, d, w)[:3])
    pairs = ((a, expected.a), (U, expected.control.U), (F, expected.F))
    for name, (value, number) in zip(("q̈", "U", "F"), pairs, strict=True):
        if not agrees(value, number):
            raise PinforceError(
                f"the controller '{loop.controller.label}' or the environment '{loop.environment.title}' "
                f"gives another {name} on CasADi symbols than on numbers (a float() or a branch on a "
                "value: write it with pinforce.ops, docs/extending.md)"
            )
    return symbolic


class CompiledRun:
    """The loop as native code (see the module), with the arguments of :func:`pinforce.simulate`;
    compiled at first use, then loaded from the cache."""

    def __init__(
        self,
        loop: ClosedLoop,
        *,
        duration: float,
        dt: float,
        integrator: str = "rk4",
        control_period: float | None = None,
        max_joint_speed: float = 100.0,
    ) -> None:
        reason = unsupported_robot(loop.robot)
        if reason:
            raise PinforceError(f"cannot compile this run: {reason}")
        if integrator not in INTEGRATORS:
            raise PinforceError(f"unknown integrator '{integrator}'; choose one of {', '.join(INTEGRATORS)}")
        robot, controller = loop.robot, loop.controller
        self.robot, self.dt, self.integrator = robot, dt, integrator
        self.max_joint_speed = max_joint_speed
        self.steps = steps_of(duration, dt)
        hold_every = steps_of(control_period, dt, "control period") if control_period else 0
        n, p = robot.n, robot.p
        terms = tuple(
            {"n": n, "p": p, "task": robot.task_dim, "1": 1}[term.size] for term in controller.terms
        )
        try:
            symbolic = trace(loop, Layout(n, p, terms, 0, 0, integrator == "rk4"), dt, bool(hold_every))
        except PinforceError as exc:
            raise PinforceError(f"cannot compile this run: {exc}") from None
        self.packings, self.layout, self.discrete = symbolic.packings, symbolic.layout, symbolic.discrete
        self.terms = controller.terms
        self.times = np.arange(self.steps + 1) * self.dt
        grids = sample_run(loop.trajectory, self.times, dt, self.layout.rk4)
        self.reference = grids[0]
        columns = [np.zeros((self.steps + 1, 1))]
        for grid in grids:
            columns.append(flat_reference(grid))
        if hold_every:
            columns[0][::hold_every] = 1.0
        self.inputs = np.hstack(columns).T  # (r, samples): one column per step
        self.function = compiled(symbolic.run(self.steps + 1))
        self.draws = [(draw.path, draw.size) for draw in symbolic.step_draws]
        # the samples whose evaluation calls the law, and so draws: all, or one a control period
        self.drawing = np.arange(self.steps + 1)[:: hold_every or 1]

    @classmethod
    def from_setup(cls, setup: Setup) -> CompiledRun:
        """The run of a built scenario, as :func:`pinforce.run_simulation` simulates it."""
        sim = setup.scenario.simulation
        return cls(
            setup.loop,
            duration=sim.duration,
            dt=sim.dt,
            integrator=sim.integrator,
            control_period=sim.control_period or None,
            max_joint_speed=sim.max_joint_speed,
        )

    def params(self, controller: Controller, environment: Environment) -> np.ndarray:
        """P: the parameters of this law and environment, of the structure it was compiled for."""
        law, env = self.packings
        return np.concatenate(
            (law.pack(controller.parameters(), "law"), env.pack(environment.parameters(), "environment"))
        )

    def run(
        self,
        controller: Controller,
        environment: Environment,
        q0: np.ndarray,
        lyapunov: Lyapunov | None = None,
    ) -> Result:
        """The run from (q0, 0) with this law and environment (of the types it was compiled for)."""
        L = self.layout
        initial = {name: np.array(value, dtype=float) for name, value in states(controller).items()}
        x0 = np.concatenate((q0, np.zeros(L.n + L.held), self.discrete.pack(initial, "law's state")))
        start = time.perf_counter()
        P, W = self.params(controller, environment), self._draws(controller)
        recorded, stepped = self.function(x0, self.inputs, P, W)
        wall = time.perf_counter() - start
        samples, after = recorded.T, stepped.T
        count, status, message = self._cut(after)
        return self._result(samples[:count], count, lyapunov, status, message, wall)

    def _draws(self, controller: Controller) -> np.ndarray:
        """W (draws, samples): each sample's random draws, by the law's own generators (copies: the
        law's are not moved), in the order the Python path draws them; zero where the law is held."""
        W = np.zeros((sum(size for _, size in self.draws), self.steps + 1))
        if not self.draws:
            return W
        given = generators(controller)
        per_call = {path: sum(size for p, size in self.draws if p == path) for path, _ in self.draws}
        drawn = {
            path: copy.deepcopy(given[path]).standard_normal((len(self.drawing), total))
            for path, total in per_call.items()
        }
        row, used = 0, dict.fromkeys(per_call, 0)
        for path, size in self.draws:
            W[row : row + size, self.drawing] = drawn[path][:, used[path] : used[path] + size].T
            row, used[path] = row + size, used[path] + size
        return W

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
        """The run's :class:`Result`, made by the recorder of the Python path from these samples."""
        L = self.layout
        n, p = L.n, L.p
        cuts = np.cumsum([n, n, p, p, n, p, *L.terms, 1])[:-1]
        q, v, X, Xdot, U, F, *terms, T = np.split(samples, cuts, axis=1)
        recorder = Recorder(
            count, self.robot, self.terms, lyapunov, (self.times[:count].copy(), self.reference)
        )
        recorder.fill(count, q, v, X, Xdot, U, F, terms, T[:, 0])
        return recorder.result(self.dt, self.integrator, status, message, wall)
