"""The built-in laws and environments on CasADi symbols, their numbers taken as inputs.

Each form packs the numbers of one built-in object into a flat vector P
(:meth:`Form.pack`) and builds its expression from the symbols of P, so that a run
with other gains or another stiffness reuses the same compiled code. The formulas
are those of the Python types, in the same order of operations:

- law (8)-(9) (:class:`~pinforce.control.robust.RobustTrackingController`), PD
  (:class:`~pinforce.control.pd.PDController`) and sliding mode
  (:class:`~pinforce.control.sliding_mode.SlidingModeController`), each with or without
  the null-space posture term (:class:`~pinforce.control.nullspace.NullSpacePosture`);
- model (7) (:class:`~pinforce.world.environments.paper_model.PaperForceModel`), the
  circular and the plane wall (with their friction), free space.

A controller of the user's own opts in by setting ``symbolic = True``: its
``compute`` is then called once on symbols (its numbers become constants of the code);
see docs/performance.md.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from pinforce.control.base import Controller, ControlOutput
from pinforce.control.nullspace import NullSpacePosture
from pinforce.control.pd import PDController
from pinforce.control.robust import RobustTrackingController
from pinforce.control.sliding_mode import SlidingModeController
from pinforce.robot.model import KinematicState
from pinforce.world.environments.base import Environment
from pinforce.world.environments.circular_wall import CircularWall
from pinforce.world.environments.free_space import FreeSpace
from pinforce.world.environments.paper_model import PaperForceModel
from pinforce.world.environments.plane_wall import PlaneWall
from pinforce.world.trajectories.base import Reference

Sym = Any  # a CasADi SX expression (CasADi's own annotations do not cover its operators)


class Form(NamedTuple):
    """How one object type runs on symbols: its numbers as a vector, its expression of them, and the
    keys of its table that only change those numbers (a sweep over them reuses the compiled code)."""

    pack: Callable[[Any], np.ndarray]
    build: Callable[..., Any]  # (P, ...) -> the expression
    keys: tuple[str, ...] = ()


Solve = Callable[[Sym], Sym]  # B (n, k) -> M(q)⁻¹ B, at the evaluation's q


def _mat(P: Sym, start: int, p: int) -> Sym:
    """The (p, p) matrix stored row by row in P[start : start + p²]."""
    return ca.reshape(P[start : start + p * p], p, p).T


def _robust_pack(law: RobustTrackingController) -> np.ndarray:
    g = law.gains
    return np.concatenate((g.Kp.ravel(), g.Kv.ravel(), g.Lambda.ravel(), [g.K], g.C))


def _robust(P: Sym, state: KinematicState, ref: Reference, p: int, solve: Solve) -> ControlOutput:
    """Law (8)-(9): σ = C ė + (C Λ) e, U = Jᵀ[Kp e + Kv ė] + K|σ| Jᵀ ė + G."""
    Kp, Kv, Lambda = _mat(P, 0, p), _mat(P, p * p, p), _mat(P, 2 * p * p, p)
    K, C = P[3 * p * p], P[3 * p * p + 1 : 3 * p * p + 1 + p].T
    e, e_dot = ref.Xd - state.X, ref.Xd_dot - state.Xdot
    sigma = (C @ Lambda) @ e + C @ e_dot
    J = state.J
    U_pd = J.T @ (Kp @ e + Kv @ e_dot)
    U_robust = (K * ca.fabs(sigma)) * (J.T @ e_dot)
    return ControlOutput(U_pd + U_robust + state.G, (U_pd, U_robust, sigma))


def _pd_pack(law: PDController) -> np.ndarray:
    return np.concatenate((law.Kp.ravel(), law.Kv.ravel()))


def _pd(P: Sym, state: KinematicState, ref: Reference, p: int, solve: Solve) -> ControlOutput:
    """U = Jᵀ[Kp e + Kv ė] + G."""
    e, e_dot = ref.Xd - state.X, ref.Xd_dot - state.Xdot
    U_pd = state.J.T @ (_mat(P, 0, p) @ e + _mat(P, p * p, p) @ e_dot)
    return ControlOutput(U_pd + state.G, (U_pd,))


def _sliding_pack(law: SlidingModeController) -> np.ndarray:
    g = law.gains
    return np.concatenate((g.Kp.ravel(), g.Kv.ravel(), g.Lambda.ravel(), g.eta.ravel(), [g.boundary_layer]))


def _sliding(P: Sym, state: KinematicState, ref: Reference, p: int, solve: Solve) -> ControlOutput:
    """s = ė + Λ e, U = Jᵀ[Kp e + Kv ė + η sat(s/φ)] + G; sat = sign for φ = 0."""
    Kp, Kv, Lambda, eta = (_mat(P, i * p * p, p) for i in range(4))
    phi = P[4 * p * p]
    e, e_dot = ref.Xd - state.X, ref.Xd_dot - state.Xdot
    s = e_dot + Lambda @ e
    switch = ca.if_else(phi == 0, ca.sign(s), ca.fmin(ca.fmax(s / phi, -1.0), 1.0))
    JT = state.J.T
    U_pd = JT @ (Kp @ e + Kv @ e_dot)
    U_switch = JT @ (eta @ switch)
    return ControlOutput(U_pd + U_switch + state.G, (U_pd, U_switch, s))


CONTROLLER_FORMS: dict[type[Controller], Form] = {
    RobustTrackingController: Form(_robust_pack, _robust, ("Kp", "Kv", "Lambda", "K", "C")),
    PDController: Form(_pd_pack, _pd, ("Kp", "Kv")),
    SlidingModeController: Form(_sliding_pack, _sliding, ("Kp", "Kv", "Lambda", "eta", "boundary_layer")),
}


def _friction(n: Sym, Xdot: Sym, normal: Sym, mu: Sym, slip: Sym) -> Sym:
    """F_t = μ f_n v_t / √(|v_t|² + v_s²), v_t = (I − n nᵀ) Ẋ (:func:`friction_force`)."""
    v_t = Xdot - (n.T @ Xdot) * n
    return (mu * normal / ca.sqrt(v_t.T @ v_t + slip**2)) * v_t


def _wall_force(inside: Sym, magnitude: Sym, direction: Sym, n: Sym, Xdot: Sym, P: Sym) -> Sym:
    """direction × magnitude (+ friction) while inside and pushing, else 0; P ends with (b, μ, v_s)."""
    F = direction * magnitude + _friction(n, Xdot, magnitude, P[-2], P[-1])
    return ca.if_else(ca.logic_and(inside > 0, magnitude > 0), F, ca.SX.zeros(F.shape))


def _circular_pack(wall: CircularWall) -> np.ndarray:
    return np.concatenate(
        (
            wall.center,
            [wall.radius],
            wall.stiffness.ravel(),
            [wall.damping, wall.friction, wall.slip_velocity],
        )
    )


def _circular(P: Sym, X: Sym, Xdot: Sym, ref: Reference, p: int) -> Sym:
    """F = n max(0, kₙ δ + b δ̇) inside the circle's wall, n = (X − c)/r, δ = r − R, kₙ = nᵀ(Ke + ΔKe)n."""
    dx, dy = X[0] - P[0], X[1] - P[1]
    r = ca.sqrt(dx * dx + dy * dy)
    nx, ny = dx / r, dy / r
    s00, s01, s10, s11 = P[3], P[4], P[5], P[6]
    k_normal = nx * (s00 * nx + s01 * ny) + ny * (s10 * nx + s11 * ny)
    depth = r - P[2]
    magnitude = k_normal * depth + P[7] * (nx * Xdot[0] + ny * Xdot[1])
    n = ca.vertcat(nx, ny)
    return _wall_force(depth, magnitude, n, n, Xdot, P)


def _plane_pack(wall: PlaneWall) -> np.ndarray:
    values = [wall.normal_stiffness, wall.damping, wall.friction, wall.slip_velocity]
    return np.concatenate((wall.point, wall.unit_normal, values))


def _plane(P: Sym, X: Sym, Xdot: Sym, ref: Reference, p: int) -> Sym:
    """F = −n max(0, kₙ δ − b nᵀẊ) below the plane, δ = nᵀ(P − X)."""
    point, n = P[:p], P[p : 2 * p]
    depth = (point - X).T @ n
    magnitude = P[2 * p] * depth - P[2 * p + 1] * (n.T @ Xdot)
    return _wall_force(depth, magnitude, -n, n, Xdot, P)


SURFACE_NUMBERS = ("Ke", "delta_Ke", "damping", "friction", "slip_velocity")  # not depth: it moves Xd
ENVIRONMENT_FORMS: dict[type[Environment], Form] = {
    PaperForceModel: Form(
        lambda env: env.stiffness.ravel(),
        lambda P, X, Xdot, ref, p: _mat(P, 0, p) @ (ref.Xd - X),
        ("Ke", "delta_Ke"),
    ),
    CircularWall: Form(_circular_pack, _circular, SURFACE_NUMBERS),
    PlaneWall: Form(_plane_pack, _plane, SURFACE_NUMBERS),
    FreeSpace: Form(lambda env: np.zeros(0), lambda P, X, Xdot, ref, p: ca.SX.zeros(p)),
}


def _null_space(inner: Form) -> Form:
    """The inner law's form plus the posture term of :class:`NullSpacePosture`:

    τ₀ = Kp_null (q_posture − q) − Kv_null q̇,   J̄ = M⁻¹Jᵀ (J M⁻¹ Jᵀ)⁻¹,   τ_null = τ₀ − Jᵀ J̄ᵀ τ₀.
    """

    def pack(c: NullSpacePosture) -> np.ndarray:
        return np.concatenate((inner.pack(c.task), c.posture, c.Kp.ravel(), c.Kv.ravel()))

    def build(P: Sym, state: KinematicState, ref: Reference, p: int, solve: Solve) -> ControlOutput:
        n = state.q.shape[0]
        start = P.shape[0] - n - 2 * n * n
        out = inner.build(P[:start], state, ref, p, solve)
        Kp, Kv = _mat(P, start + n, n), _mat(P, start + n + n * n, n)
        tau0 = Kp @ (P[start : start + n] - state.q) - Kv @ state.v
        J = state.J
        Minv_JT = solve(J.T)  # (n, p)
        Jbar = Minv_JT @ ca.inv(J @ Minv_JT)
        tau = tau0 - J.T @ (Jbar.T @ tau0)
        return ControlOutput(out.U + tau, (*out.terms, tau))

    return Form(pack, build, inner.keys)


def controller_form(controller: Controller) -> Form | None:
    """The form of a built-in law (with the null-space posture term or not), a form calling the
    ``compute`` of a controller that opted in (``symbolic = True``), or None."""
    if type(controller) is NullSpacePosture:
        inner = controller_form(controller.task)
        return None if inner is None else _null_space(inner)
    form = CONTROLLER_FORMS.get(type(controller))
    if form is not None:
        return form
    if controller.symbolic:
        return Form(lambda _: np.zeros(0), lambda P, state, ref, p, solve: controller.compute(state, ref))
    return None


def environment_form(environment: Environment) -> Form | None:
    return ENVIRONMENT_FORMS.get(type(environment))
