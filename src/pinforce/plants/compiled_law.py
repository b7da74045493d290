"""The law's compiled form on any plant: native code of one kinematic state, called by the sampled
driver (:mod:`pinforce.plants.drive`) once per control period.

The law's symbolic form (:func:`pinforce.compiled.forms.controller_form`: law (8)-(9), PD, sliding
mode, each with or without the null-space posture term, or a law that opted in with
``symbolic = True``) is built on the symbols of one state and one reference sample,

    inputs   q (n), q̇ (n), X (p), Ẋ = J q̇ (p), J (p, n), G (n), M (n, n), Xd, Ẋd, Ẍd (p),
             P (the law's numbers)
    outputs  U (n), then the law's terms, in the order of its ``terms``

and compiled to C (:func:`pinforce.compiled.codegen.compiled`, cached). The kinematics stay
Pinocchio's, at the measured (q, q̇); M = CRBA(q) of the law's own model (a null-space law's
``robot``) enters only through the null-space term's M⁻¹Jᵀ (solve(B) = M \\ B). The Python law and
this code compute the same formulas in the same order (tests/plants/test_compiled_law.py: equal
to 1e-9 on the MuJoCo plant).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pinforce.control.base import Controller, ControlOutput
from pinforce.errors import PinforceError
from pinforce.robot.model import KinematicState, Robot
from pinforce.world.trajectories.base import Reference


class CompiledLaw:
    """``controller``'s law as native code; called as the law is, ``law(state, ref) -> ControlOutput``.

    Raises :class:`PinforceError` (one line) for a law that has no compiled form, or a pose task."""

    def __init__(self, controller: Controller, robot: Robot) -> None:
        import casadi as ca

        from pinforce.compiled.codegen import compiled
        from pinforce.compiled.forms import controller_form

        form = controller_form(controller)
        if form is None:
            raise PinforceError(
                f"the law '{controller.title}' has no compiled form (a decorated or plug-in law without "
                "symbolic = True): drive it as Python, the default"
            )
        if robot.r:
            raise PinforceError("the compiled law on a plant drives position tasks only; this is a pose task")
        n, p = robot.n, robot.p
        self.model: Robot = getattr(controller, "robot", None) or robot  # whose M the law solves with
        self.P = np.asarray(form.pack(controller), dtype=float)
        sym: Any = ca.SX.sym  # CasADi symbols stand where the law takes arrays
        q, v, X, Xdot, G = sym("q", n), sym("v", n), sym("X", p), sym("Xdot", p), sym("G", n)
        J, M, P = sym("J", p, n), sym("M", n, n), sym("P", self.P.size)
        Xd, Xd_dot, Xd_ddot = sym("Xd", p), sym("Xd_dot", p), sym("Xd_ddot", p)
        state = KinematicState(q, v, X, Xdot, J, G)
        out = form.build(P, state, Reference(Xd, Xd_dot, Xd_ddot), p, lambda B: ca.solve(M, B))
        outputs = [out.U, *(ca.densify(ca.SX(t)) for t in out.terms)]
        function = ca.Function(
            "pinforce_law", [q, v, X, Xdot, J, G, M, Xd, Xd_dot, Xd_ddot, P], [ca.densify(o) for o in outputs]
        )
        self.call = compiled(function)

    def __call__(self, state: KinematicState, ref: Reference) -> ControlOutput:
        M = self.model.mass_matrix(state.q)
        values = self.call(
            state.q,
            state.v,
            state.X,
            state.Xdot,
            state.J,
            state.G,
            M,
            ref.Xd,
            ref.Xd_dot,
            ref.Xd_ddot,
            self.P,
        )
        terms: list[Any] = [
            float(v[0, 0]) if v.size == 1 else v.reshape(-1) for v in (np.asarray(t) for t in values[1:])
        ]
        return ControlOutput(np.asarray(values[0]).reshape(-1), tuple(terms))
