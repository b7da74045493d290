"""The closed loop of :mod:`pinforce.simulation.loop` on symbols: one step, and a whole run.

One step maps the state x = (q, q̇, U_held, terms_held) and the step's inputs
r = (resample, Xd, Ẋd, Ẍd at t [, at t + h/2, at t + h for RK4]) to the next state and
the sample recorded at t, exactly as :func:`pinforce.simulate` does:

    q̈ = ABA(q, q̇, U − Jᵀ F)   (1), U from the law, F from the environment,

then semi-implicit Euler, or RK4 with the reference sampled at t, t + h/2 and t + h.

With a control period (zero-order hold) the law is sampled when ``resample`` is 1
and held otherwise, RK4's stages included. The run is the step accumulated over
the steps (``mapaccum``), the numbers of the law and the environment (P) an input.
The evaluation is :meth:`ClosedLoop.evaluate` and the step the integrator's own
(:data:`~pinforce.simulation.integrators.STEPPERS`), on symbols, with the run's law
and environment on symbols (:mod:`pinforce.compiled.traced`): this module holds the
order of a step's parts and the layout of its vectors, no formula of a law, an
environment, the dynamics' closure or an integrator.
"""

from __future__ import annotations

from itertools import pairwise
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from pinforce.compiled.traced import Draw, Packing, Traced, on_symbols
from pinforce.control.base import Controller, ControlOutput
from pinforce.parameters import generators, set_states, states
from pinforce.robot.model import KinematicState, Robot
from pinforce.simulation.integrators import STEPPERS
from pinforce.simulation.loop import ClosedLoop, Evaluation
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference, Samples

Sym = Any  # a CasADi SX expression (CasADi's own annotations do not cover its operators)
CALL_FROM = 6  # [joints] from this many on, the step calls one evaluation (SymbolicLoop.stage)


def reference_of(r: Sym, start: int, p: int, pose: bool) -> Reference:
    """The reference stored from ``start`` in r, as :func:`flat_reference` lays it out."""
    Xd, Xd_dot, Xd_ddot = (r[start + i * p : start + (i + 1) * p] for i in range(3))
    if not pose:
        return Reference(Xd, Xd_dot, Xd_ddot)
    at = start + 3 * p
    R_d = ca.reshape(r[at : at + 9], 3, 3)
    return Reference(Xd, Xd_dot, Xd_ddot, R_d, r[at + 9 : at + 12], r[at + 12 : at + 15])


def flat_reference(samples: Samples) -> np.ndarray:
    """The reference at N samples as the compiled step reads it (N, Layout.reference): Xd, Ẋd, Ẍd,
    and a pose task's R_d column by column, ω_d and ω̇_d."""
    parts = [samples.Xd, samples.Xd_dot, samples.Xd_ddot]
    if samples.R_d is not None:
        assert samples.omega_d is not None and samples.omega_d_dot is not None
        R_d = np.asarray(samples.R_d)
        parts += [R_d.transpose(0, 2, 1).reshape(len(R_d), 9), samples.omega_d, samples.omega_d_dot]
    return np.hstack(parts)


def flat_sample(ref: Reference) -> np.ndarray:
    """One reference sample as :func:`flat_reference` lays it out."""
    return flat_reference(Samples._make(None if x is None else np.asarray(x)[None] for x in ref))[0]


def _draws(calls: list[Draw]) -> Sym:
    """The symbols of the random draws, one after the other: an input of the step (size 0 if none)."""
    return ca.vertcat(*(call.symbol for call in calls)) if calls else _sym("w", 0)


def _sym(name: str, *shape: int) -> Sym:
    """A CasADi symbol, typed as the numbers it stands for are (the loop's own code takes both)."""
    return ca.SX.sym(name, *shape)


NO_STATES = Packing((), ())  # a law that keeps no state across calls


class Layout(NamedTuple):
    """Sizes of the run's vectors: state x, step input r, recorded sample, P of the law and environment."""

    n: int
    p: int
    terms: tuple[int, ...]  # size of each term of the law
    law_params: int
    environment_params: int
    rk4: bool
    discrete: int = 0  # the law's states across calls (its STATE), flat
    pose: bool = False  # a pose task: the reference has R_d, ω_d and ω̇_d too

    @property
    def reference(self) -> int:
        """One reference: Xd, Ẋd, Ẍd [, R_d (column by column), ω_d, ω̇_d]."""
        return 3 * self.p + (15 if self.pose else 0)

    @property
    def held(self) -> int:
        return self.n + sum(self.terms)

    @property
    def state(self) -> int:
        """q, q̇, the held (U, terms), the law's states."""
        return 2 * self.n + self.held + self.discrete

    @property
    def step_input(self) -> int:
        return 1 + (3 if self.rk4 else 1) * self.reference

    @property
    def sample(self) -> int:
        """q, q̇, X, Ẋ, U, F, the terms, T."""
        return 3 * self.n + 3 * self.p + sum(self.terms) + 1

    @property
    def params(self) -> int:
        return self.law_params + self.environment_params


def _sx(value: Any) -> Sym:
    """A value as a CasADi expression (a numpy array of numbers, e.g. a zero force, becomes one)."""
    return ca.SX(value)


class _Guarded:
    """A law or an environment on symbols whose failure there is one line naming it (:func:`on_symbols`),
    its outputs CasADi expressions (a numpy array of numbers, e.g. a zero force, becomes one)."""

    def __init__(self, obj: Any, what: str) -> None:
        self.obj, self.what = obj, what

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        with on_symbols(self.what):
            U, terms = self.obj.compute(state, ref)
            return ControlOutput(_sx(U), tuple(_sx(term) for term in terms))

    def compute_force(self, X: Sym, Xdot: Sym, ref: Reference) -> Sym:
        with on_symbols(self.what):
            return _sx(self.obj.compute_force(X, Xdot, ref))


class _OnSymbols(ClosedLoop):
    """:meth:`ClosedLoop.evaluate` itself, on symbols: its robot a
    :class:`~pinforce.compiled.traced.SymbolicModel`, its law and environment on the slices of P.
    ``T`` is the kinetic energy [J] of the last evaluation's state."""

    def __init__(self, model: Any, controller: Any, environment: Any, law: Any, draws: list[Draw]) -> None:
        self.robot, self.controller, self.environment = model, controller, environment
        self.law = law  # the law on symbols itself, whose states its calls move
        self.draws = draws  # its random generators' calls so far

    @property
    def T(self) -> Sym:
        return self.robot.last_kinetic_energy()


class _Calling:
    """The loop whose every evaluation is a call of :meth:`SymbolicLoop.stage`, not its inlined code."""

    def __init__(self, symbolic: SymbolicLoop, P: Sym) -> None:
        self.symbolic, self.P, self.T = symbolic, P, None

    def evaluate(
        self, t: float, q: Sym, v: Sym, held: ControlOutput | None = None, ref: Reference | None = None
    ) -> Evaluation:
        assert ref is not None  # the compiled step always passes its reference
        inputs = [q, v, ca.vertcat(*(ca.vec(x) for x in ref if x is not None)), self.P]
        if held is not None:
            inputs.append(ca.vertcat(held.U, *held.terms))
        a, X, Xdot, U, F, *terms, self.T = self.symbolic.stage(held is not None).call(inputs, False, True)
        state = KinematicState(q, v, X, Xdot, None, None)  # type: ignore[arg-type]
        return Evaluation(a, state, ref, ControlOutput(U, tuple(terms)), F)


class SymbolicLoop:
    """Robot (1) + a law + an environment on symbols, as CasADi functions of one step and of a run;
    ``packings`` say where the law's and the environment's parameters lie in P."""

    def __init__(
        self,
        robot: Robot,
        controller: Controller,
        environment: Environment,
        packings: tuple[Packing, Packing],
        layout: Layout,
        dt: float,
        hold: bool,
        discrete: Packing = NO_STATES,
    ) -> None:
        self.robot, self.controller, self.environment, self.packings = (
            robot,
            controller,
            environment,
            packings,
        )
        self.layout, self.dt, self.hold, self.discrete = layout, dt, hold, discrete
        self.generators = {id(g): path for path, g in generators(controller).items()}
        self.step_draws: list[Draw] = []  # the step's calls of the generators, once it is built
        self._stages: dict[bool, ca.Function] = {}  # held or not -> one evaluation (stage)

    def _inline(self, P: Sym, d: Sym | None = None) -> _OnSymbols:
        """The loop on symbols, the law's and the environment's numbers the slices of P, the law's
        states those of d."""
        law, environment = self.packings
        traced = Traced(self.generators)
        controller, env = self.controller, self.environment
        with on_symbols(f"the controller '{controller.label}' ({type(controller).__name__})"):
            on_law = traced.on(controller, law, P[: self.layout.law_params])
        with on_symbols(f"the environment '{env.title}' ({type(env).__name__})"):
            on_env = traced.on(env, environment, P[self.layout.law_params :])
        if d is not None:
            set_states(on_law, self.discrete.symbols(d))
        return _OnSymbols(
            traced.model(self.robot),
            _Guarded(on_law, f"the controller '{controller.label}' ({type(controller).__name__})"),
            _Guarded(on_env, f"the environment '{env.title}' ({type(env).__name__})"),
            on_law,
            traced.draws,
        )

    def _loop(self, P: Sym, d: Sym) -> _OnSymbols | _Calling:
        """The loop the step evaluates: inlined below :data:`CALL_FROM` joints, where a call costs 15 %
        of an evaluation (planar3) and compiling RK4's four takes under a second, and for a law with
        states (each call moves them); calls above."""
        if self.layout.n < CALL_FROM or self.layout.discrete or self.generators:
            return self._inline(P, d)
        return _Calling(self, P)

    def _states(self, loop: _OnSymbols | _Calling) -> Sym:
        """The law's states after the calls so far, flat as :attr:`discrete` packs them."""
        assert isinstance(loop, _OnSymbols)
        now = states(loop.law)
        return ca.vertcat(*(ca.vec(_sx(now[name])) for name in self.discrete.names))

    def _held(self, values: Sym) -> ControlOutput:
        """The held (U, terms) stored in ``values``."""
        n = self.layout.n
        return ControlOutput(values[:n], tuple(self._split(values[n:])))

    def evaluation(self) -> ca.Function:
        """(q, q̇, [Xd; Ẋd; Ẍd], P, the law's states) → (q̈, U, F, the terms): one evaluation, to check
        against Python."""
        L = self.layout
        q, v, P, d = _sym("q", L.n), _sym("v", L.n), _sym("P", L.params), _sym("d", L.discrete)
        r: Sym = _sym("ref", L.reference)
        loop = self._inline(P, d)
        first = loop.evaluate(0.0, q, v, None, reference_of(r, 0, L.p, L.pose))
        outputs = [first.a, first.control.U, first.F, *first.control.terms]
        self.evaluation_draws = list(loop.draws)
        return ca.Function("evaluation", [q, v, r, P, d, _draws(loop.draws)], outputs)

    def stage(self, held: bool) -> ca.Function:
        """One evaluation as a function of its own, (q, q̇, [Xd; Ẋd; Ẍd], P[, the held (U, terms)])
        → (q̈, X, Ẋ, U, F, the terms, T), that the step calls without inlining it: the C compiler
        sees one evaluation's code, not RK4's four (a third of the compile time and less, at the same
        speed: docs/performance.md, issue 22, point 6)."""
        if held not in self._stages:
            L = self.layout
            q, v, P = _sym("q", L.n), _sym("v", L.n), _sym("P", L.params)
            r: Sym = _sym("ref", L.reference)
            command = _sym("held", L.held) if held else None
            loop = self._inline(P)
            ev = loop.evaluate(
                0.0, q, v, self._held(command) if held else None, reference_of(r, 0, L.p, L.pose)
            )
            outputs = [ev.a, ev.state.X, ev.state.Xdot, ev.control.U, ev.F, *ev.control.terms, loop.T]
            inputs = [q, v, r, P] + ([command] if held else [])
            self._stages[held] = ca.Function(
                "held_stage" if held else "stage", inputs, outputs, {"cse": True}
            )
        return self._stages[held]

    def step(self) -> ca.Function:
        """(x, r, P) → (x⁺, the sample at t): the first evaluation at t, with the law sampled or held,
        then the integrator's own step (:data:`~pinforce.simulation.integrators.STEPPERS`) on symbols."""
        L, h = self.layout, self.dt
        n = L.n
        x, P = _sym("x", L.state), _sym("P", L.params)
        r: Sym = _sym("r", L.step_input)
        q, v = x[:n], x[n : 2 * n]
        before, d = x[2 * n : 2 * n + L.held], x[2 * n + L.held :]
        refs = [
            reference_of(r, 1 + L.reference * i, L.p, L.pose) for i in range(3 if L.rk4 else 1)
        ]  # t [, t + h/2, t + h]
        loop = self._loop(P, d)
        held: ControlOutput | None = None
        if self.hold:
            fresh = loop.evaluate(0.0, q, v, None, refs[0]).control
            held = self._held(ca.if_else(r[0] > 0, ca.vertcat(fresh.U, *fresh.terms), before))
        first = loop.evaluate(0.0, q, v, held, refs[0])
        T: Sym = loop.T
        stepper = STEPPERS["rk4" if L.rk4 else "euler"]
        ahead = (refs[1], refs[2]) if L.rk4 else None
        q_next, v_next = stepper(loop, 0.0, q, v, h, first, held, ahead)  # type: ignore[arg-type]
        kept: Sym = ca.vertcat(held.U, *held.terms) if held is not None else before
        d_next: Sym = self._states(loop) if L.discrete else d
        if L.discrete and self.hold:  # the law ran only if it was sampled
            d_next = ca.if_else(r[0] > 0, d_next, d)
        x_next = ca.vertcat(q_next, v_next, kept, d_next)
        control, state = first.control, first.state
        sample = ca.vertcat(q, v, state.X, state.Xdot, control.U, first.F, *control.terms, T)
        self.step_draws = list(loop.draws) if isinstance(loop, _OnSymbols) else []
        w = _draws(self.step_draws)
        return ca.Function("step", [x, r, P, w], [x_next, sample], {"cse": True})

    def _split(self, values: Sym) -> list[Sym]:
        """The terms, each its slice of ``values``."""
        ends = [int(e) for e in np.cumsum([0, *self.layout.terms])]
        return [values[a:b] for a, b in pairwise(ends)]

    def run(self, samples: int) -> ca.Function:
        """(x0, R (r, samples), P, W (draws, samples)) → (the samples (sample, samples), the states
        after each step); W's column k holds the random draws of step k, in the order of the calls."""
        L = self.layout
        steps = self.step().mapaccum("steps", samples)
        x0, R, P = ca.MX.sym("x0", L.state), ca.MX.sym("R", L.step_input, samples), ca.MX.sym("P", L.params)
        W = ca.MX.sym("W", sum(draw.size for draw in self.step_draws), samples)
        states, recorded = steps(x0, R, ca.repmat(P, 1, samples), W)
        return ca.Function("run", [x0, R, P, W], [ca.densify(recorded), ca.densify(states)])
