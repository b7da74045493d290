"""The closed loop of :mod:`pinforce.simulation.loop` on symbols: one step, and a whole run.

One step maps the state x = (q, q̇, U_held, terms_held) and the step's inputs
r = (resample, Xd, Ẋd, Ẍd at t [, at t + h/2, at t + h for RK4]) to the next state and
the sample recorded at t, exactly as :func:`pinforce.simulate` does:

    q̈ = ABA(q, q̇, U − Jᵀ F)                         (1), U from the law, F from the environment
    Euler (semi-implicit): q̇⁺ = q̇ + h q̈,  q⁺ = q + h q̇⁺
    RK4: the classical four stages, the reference sampled at t, t + h/2, t + h

With a control period (zero-order hold) the law is sampled when ``resample`` is 1
and held otherwise, RK4's stages included. The run is the step accumulated over
the steps (``mapaccum``), the numbers of the law and the environment (P) an input.
"""

from __future__ import annotations

from functools import partial
from typing import Any, NamedTuple

import casadi as ca

from pinforce.compiled.forms import Form
from pinforce.compiled.symbolic import SymbolicRobot
from pinforce.robot.model import KinematicState, Robot
from pinforce.world.trajectories.base import Reference

Sym = Any  # a CasADi SX expression (CasADi's own annotations do not cover its operators)
CALL_FROM = 6  # [joints] from this many on, the step calls one evaluation (SymbolicLoop.stage)


class Layout(NamedTuple):
    """Sizes of the run's vectors: state x, step input r, recorded sample, P of the law and environment."""

    n: int
    p: int
    terms: tuple[int, ...]  # size of each term of the law
    law_params: int
    environment_params: int
    rk4: bool

    @property
    def held(self) -> int:
        return self.n + sum(self.terms)

    @property
    def state(self) -> int:
        return 2 * self.n + self.held

    @property
    def step_input(self) -> int:
        return 1 + (9 if self.rk4 else 3) * self.p

    @property
    def sample(self) -> int:
        """q, q̇, X, Ẋ, U, F, the terms, T."""
        return 3 * self.n + 3 * self.p + sum(self.terms) + 1

    @property
    def params(self) -> int:
        return self.law_params + self.environment_params


class SymbolicLoop:
    """Robot (1) + a law's form + an environment's form, as CasADi functions of one step and of a run."""

    def __init__(
        self, robot: Robot, law: Form, environment: Form, layout: Layout, dt: float, hold: bool
    ) -> None:
        self.model = SymbolicRobot(robot)
        self.law, self.environment, self.layout = law, environment, layout
        self.dt, self.hold = dt, hold
        self._stages: dict[bool, ca.Function] = {}  # held or not -> one evaluation (stage)

    def _evaluate(
        self, q: Sym, v: Sym, ref: Reference, P: Sym, held: Sym | None
    ) -> tuple[Sym, Sym, Sym, Sym, Sym, list[Sym], Sym]:
        """q̈, X, Ẋ, U, F, the terms and T at (q, q̇); the held (U, terms) if given."""
        L = self.layout
        kin = self.model.kinematics(q)
        X, J = self.model.task(kin)
        Xdot = J @ v
        if held is None:
            state = KinematicState(q, v, X, Xdot, J, self.model.gravity_torque(kin))
            solve = partial(self.model.solve_mass, kin)  # M⁻¹ B, for a law that needs it
            U, terms = self.law.build(P[: L.law_params], state, ref, L.p, solve)
            terms = [ca.SX(term) for term in terms]
        else:
            U, terms = held[: L.n], self._split(held[L.n :])
        F = self.environment.build(P[L.law_params :], X, Xdot, ref, L.p)
        a, T = self.model.forward_dynamics(kin, v, U - J.T @ F)
        return a, X, Xdot, U, F, terms, T

    def evaluation(self) -> ca.Function:
        """(q, q̇, [Xd; Ẋd; Ẍd], P) → (q̈, U, F, the terms): one evaluation, to check against Python."""
        L = self.layout
        q, v, P = ca.SX.sym("q", L.n), ca.SX.sym("v", L.n), ca.SX.sym("P", L.params)
        r: Sym = ca.SX.sym("ref", 3 * L.p)
        a, _, _, U, F, terms, _ = self._evaluate(q, v, self._reference(r, 0), P, None)
        return ca.Function("evaluation", [q, v, r, P], [a, U, F, *terms])

    def _reference(self, r: Sym, start: int) -> Reference:
        """The (Xd, Ẋd, Ẍd) stored from ``start`` in r."""
        p = self.layout.p
        return Reference(r[start : start + p], r[start + p : start + 2 * p], r[start + 2 * p : start + 3 * p])

    def stage(self, held: bool) -> ca.Function:
        """One evaluation as a function of its own, (q, q̇, [Xd; Ẋd; Ẍd], P[, the held (U, terms)])
        → (q̈, X, Ẋ, U, F, the terms, T), that :meth:`step` calls without inlining it: the C compiler
        sees one evaluation's code, not RK4's four (a third of the compile time and less, at the same
        speed: docs/performance.md, issue 22, point 6)."""
        if held not in self._stages:
            L = self.layout
            q, v, P = ca.SX.sym("q", L.n), ca.SX.sym("v", L.n), ca.SX.sym("P", L.params)
            r: Sym = ca.SX.sym("ref", 3 * L.p)
            command = ca.SX.sym("held", L.held) if held else None
            a, X, Xdot, U, F, terms, T = self._evaluate(q, v, self._reference(r, 0), P, command)
            inputs = [q, v, r, P] + ([command] if held else [])
            name = "held_stage" if held else "stage"
            self._stages[held] = ca.Function(name, inputs, [a, X, Xdot, U, F, *terms, T], {"cse": True})
        return self._stages[held]

    def _call(
        self, q: Sym, v: Sym, r: Sym, P: Sym, held: Sym | None
    ) -> tuple[Sym, Sym, Sym, Sym, Sym, list[Sym], Sym]:
        """:meth:`_evaluate` at (q, q̇, the reference r = [Xd; Ẋd; Ẍd]): through :meth:`stage`, a call,
        from :data:`CALL_FROM` joints on; inlined below, where the call costs 15 % of an evaluation
        (planar3) and compiling the four takes under a second."""
        if self.layout.n < CALL_FROM:
            return self._evaluate(q, v, self._reference(r, 0), P, held)
        inputs = [q, v, r, P] + ([held] if held is not None else [])
        a, X, Xdot, U, F, *terms, T = self.stage(held is not None).call(inputs, False, True)
        return a, X, Xdot, U, F, terms, T

    def step(self) -> ca.Function:
        """(x, r, P) → (x⁺, the sample at t)."""
        L, h = self.layout, self.dt
        n, p = L.n, L.p
        x, P = ca.SX.sym("x", L.state), ca.SX.sym("P", L.params)
        r: Sym = ca.SX.sym("r", L.step_input)
        q, v, held = x[:n], x[n : 2 * n], x[2 * n :]
        refs = [
            r[1 + 3 * p * i : 1 + 3 * p * (i + 1)] for i in range(3 if L.rk4 else 1)
        ]  # t [, t + h/2, t + h]
        a1, X, Xdot, U, F, terms, T = self._call(q, v, refs[0], P, None)
        if self.hold:
            fresh = ca.vertcat(U, *terms)
            now = ca.if_else(r[0] > 0, fresh, held)
            U, terms = now[: L.n], self._split(now[L.n :])
            a1 = self._call(q, v, refs[0], P, now)[0]
        command = ca.vertcat(U, *terms) if self.hold else None
        if L.rk4:
            half, sixth = 0.5 * h, h / 6.0
            q2, v2 = q + half * v, v + half * a1
            a2 = self._call(q2, v2, refs[1], P, command)[0]
            q3, v3 = q + half * v2, v + half * a2
            a3 = self._call(q3, v3, refs[1], P, command)[0]
            q4, v4 = q + h * v3, v + h * a3
            a4 = self._call(q4, v4, refs[2], P, command)[0]
            q_next = q + sixth * (v + 2.0 * v2 + 2.0 * v3 + v4)
            v_next = v + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        else:
            v_next = v + h * a1
            q_next = q + h * v_next
        x_next = ca.vertcat(q_next, v_next, command if command is not None else held)
        sample = ca.vertcat(q, v, X, Xdot, U, F, *terms, T)
        return ca.Function("step", [x, r, P], [x_next, sample], {"cse": True})

    def _split(self, values: Sym) -> list[Sym]:
        out, start = [], 0
        for size in self.layout.terms:
            out.append(values[start : start + size])
            start += size
        return out

    def run(self, samples: int) -> ca.Function:
        """(x0, R (r, samples), P) → (the samples (sample, samples), the states after each step)."""
        L = self.layout
        steps = self.step().mapaccum("steps", samples)
        x0, R, P = ca.MX.sym("x0", L.state), ca.MX.sym("R", L.step_input, samples), ca.MX.sym("P", L.params)
        states, recorded = steps(x0, R, ca.repmat(P, 1, samples))
        return ca.Function("run", [x0, R, P], [ca.densify(recorded), ca.densify(states)])
