"""The law's compiled form on any plant: native code of the law at one measured state, called by the
sampled driver (:mod:`pinforce.plants.drive`) once per control period.

The law is the run's own object evaluated on symbols (:mod:`pinforce.compiled.traced`), as the
compiled loop evaluates it: its numbers the parameters P, its states across calls (``STATE``) an
input and an output, its random generators' draws an input (drawn here from the law's own
generators, in the order its calls make them), and its kinematic state that of its own model at the
measured (q, q̇), on symbols:

    (q (nq), q̇ (n), the reference (Xd, Ẋd, Ẍd [, R_d, ω_d, ω̇_d]), P, states, draws)
        → (U (n), the law's terms, the states after the call)

compiled to C (:func:`pinforce.compiled.codegen.compiled`, cached). It is checked against the Python
law at a test state before use, as the compiled loop is (tests/plants/test_compiled_law.py: equal to
1e-9 on the MuJoCo plant).
"""

from __future__ import annotations

import copy
from typing import Any

import casadi as ca
import numpy as np

from pinforce.compiled.codegen import compiled
from pinforce.compiled.loop import flat_sample, reference_of
from pinforce.compiled.traced import Packing, Traced, agrees, check_state, on_symbols, untouched
from pinforce.control.base import Controller, ControlOutput
from pinforce.errors import PinforceError
from pinforce.parameters import generators, set_states, states
from pinforce.robot.model import KinematicState, Robot
from pinforce.world.trajectories.base import Reference


class CompiledLaw:
    """``controller``'s law as native code; called as the law is, ``law(state, ref) -> ControlOutput``.

    Raises :class:`PinforceError` (one line) for a law that does not run on symbols, or gives other
    numbers there; ``ref`` is a reference sample to check it at."""

    def __init__(self, controller: Controller, robot: Robot, ref: Reference) -> None:
        self.controller, self.robot = controller, robot
        self.P = Packing.of(controller.parameters()).pack(controller.parameters(), "law")
        start = {name: np.array(value, dtype=float) for name, value in states(controller).items()}
        self.discrete = Packing.of(start)
        self.d = self.discrete.pack(start, "law's state")
        self.generators = generators(controller)
        traced = Traced({id(g): path for path, g in self.generators.items()})
        q, v = ca.SX.sym("q", robot.model.nq), ca.SX.sym("v", robot.n)
        r = ca.SX.sym("r", flat_sample(ref).size)
        P, d = ca.SX.sym("P", self.P.size), ca.SX.sym("d", self.d.size)
        what = f"the controller '{controller.label}' ({type(controller).__name__})"
        with on_symbols(what):
            law = traced.on(controller, Packing.of(controller.parameters()), P)
            set_states(law, self.discrete.symbols(d))
            U, terms = law.compute(
                traced.model(robot).update(q, v), reference_of(r, 0, robot.p, bool(robot.r))
            )
        now = states(law)
        after = [ca.vec(ca.SX(now[name])) for name in self.discrete.names]
        self.draws = [(draw.path, draw.size) for draw in traced.draws]
        w = ca.vertcat(*(draw.symbol for draw in traced.draws)) if traced.draws else ca.SX.sym("w", 0)
        outputs = [ca.densify(ca.SX(x)) for x in (U, *terms)] + [ca.vertcat(*after) if after else ca.SX(0, 1)]
        self.call = compiled(ca.Function("pinforce_law", [q, v, r, P, d, w], outputs))
        self._check(ref)

    def _check(self, ref: Reference) -> None:
        """The compiled law against the Python law at a test state, its states and generators as they
        were after; a :class:`PinforceError` naming the law if U differs."""
        law = self.controller
        state = self.robot.update(*check_state(self.robot))
        with untouched(law):  # the law's states and random generators, which the calls move
            expected = law.compute(state, ref).U
        with untouched(law):
            got = self._evaluate(state, ref, copies=True).U
        if not agrees(got, expected):
            raise PinforceError(
                f"the law '{law.label}' gives another U on CasADi symbols than on numbers (a float() or a "
                "branch on a value: write it with pinforce.ops, docs/extending.md): drive it as Python"
            )

    def _evaluate(self, state: KinematicState, ref: Reference, copies: bool = False) -> ControlOutput:
        drawn = {p: copy.deepcopy(g) for p, g in self.generators.items()} if copies else self.generators
        w = np.concatenate([np.zeros(0)] + [drawn[path].standard_normal(size) for path, size in self.draws])
        values = self.call(state.q, state.v, flat_sample(ref), self.P, self.d, w)
        *outputs, d = values
        if not copies:
            self.d = np.asarray(d).reshape(-1)
        terms: list[Any] = [
            float(t[0, 0]) if t.size == 1 else t.reshape(-1) for t in (np.asarray(x) for x in outputs[1:])
        ]
        return ControlOutput(np.asarray(outputs[0]).reshape(-1), tuple(terms))

    def __call__(self, state: KinematicState, ref: Reference) -> ControlOutput:
        return self._evaluate(state, ref)
