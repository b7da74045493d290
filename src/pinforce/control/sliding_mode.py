"""A first-order sliding-mode controller: the discontinuous law that (8) is built to avoid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinforce import ops
from pinforce.context import ControllerContext
from pinforce.control.base import CONTROLLERS, Controller, ControlOutput, Term
from pinforce.control.gains import KP, KP_ROT, KV, KV_ROT, LAMBDA, LAMBDA_ROT, task_gain
from pinforce.control.pd import PDController
from pinforce.control.task import task_error
from pinforce.errors import InvalidGain
from pinforce.matrices import check_gain
from pinforce.robot.model import KinematicState
from pinforce.schema import Key, Params
from pinforce.world.trajectories.base import Reference


@dataclass(frozen=True)
class SlidingModeGains:
    """Gains of the sliding-mode law, validated at construction.

    Kp: (p, p) symmetric positive semidefinite [N/m]; Kv, Lambda: (p, p)
    symmetric positive definite [N·s/m], [1/s]; eta: (p, p) symmetric positive
    semidefinite switching amplitude [N]; boundary_layer: φ ≥ 0 [m/s]
    (0: the pure sign function).
    """

    Kp: np.ndarray
    Kv: np.ndarray
    Lambda: np.ndarray
    eta: np.ndarray
    boundary_layer: float

    @classmethod
    def from_values(
        cls,
        p: int,
        Kp: object,
        Kv: object,
        Lambda: object,
        eta: object,
        boundary_layer: float,
        r: int = 0,
        **rot: object,
    ) -> SlidingModeGains:
        """Build from per-axis lists, scalars or matrices for a task of p position and r rotation rows
        (:func:`~pinforce.control.gains.task_gain`; ``rot`` holds Kp_rot, Kv_rot, Lambda_rot, eta_rot)."""
        return cls(
            task_gain("Kp", Kp, rot.get("Kp_rot", []), p, r),
            task_gain("Kv", Kv, rot.get("Kv_rot", []), p, r),
            task_gain("Lambda", Lambda, rot.get("Lambda_rot", []), p, r, same_units=True),
            task_gain("eta", eta, rot.get("eta_rot", []), p, r),
            float(boundary_layer),
        )

    def __post_init__(self) -> None:
        p = self.Kp.shape[0]
        check_gain("Kp", self.Kp, p, definite=False)
        check_gain("Kv", self.Kv, p, definite=True)
        check_gain("Lambda", self.Lambda, p, definite=True)
        check_gain("eta", self.eta, p, definite=False)
        if not (np.isfinite(self.boundary_layer) and self.boundary_layer >= 0.0):
            raise InvalidGain(f"boundary layer must be a finite number >= 0 m/s, got {self.boundary_layer}")

    @property
    def p(self) -> int:
        return int(self.Kp.shape[0])


@CONTROLLERS.register("sliding-mode")
class SlidingModeController(Controller):
    """PD plus a switching term on the per-axis sliding surface s = ė + Λ e.

        U = Jᵀ [Kp e + Kv ė + η sat(s / φ)] + G,

    sat = sign for φ = 0 (first-order sliding mode: the command jumps by 2η
    every time s changes sign, so it chatters at the control rate), and the
    saturation clip(s/φ, −1, 1) within a boundary layer of width φ > 0. Compare
    law (8), whose robust term K |σ| Jᵀ ė is continuous. It declares no stability
    precondition: pinforce knows no proof of it against an environment of unknown
    stiffness (the study measures it).
    """

    title = "sliding-mode control"
    KEYS = (
        KP,
        KV,
        LAMBDA,
        Key("eta", "gain", 10.0, "N", "switching amplitude η", minimum=0.0, maximum=1e6),
        Key("boundary_layer", "number", 0.0, "m/s", "φ of sat(s/φ); 0 for sign(s)", minimum=0.0, maximum=1e3),
        KP_ROT,
        KV_ROT,
        LAMBDA_ROT,
        Key(
            "eta_rot",
            "gain",
            [],
            "N·m",
            "switching amplitude of a pose task's rotation rows",
            minimum=0.0,
            maximum=1e6,
        ),
    )
    TERMS = (
        Term("U_pd", "N·m", "Jᵀ[Kp e + Kv ė]"),
        Term("U_switch", "N·m", "Jᵀ η sat(s/φ), the switching term"),
        Term("s", "m/s", "the sliding surface s = ė + Λ e, per task row", "task"),
    )

    def __init__(self, gains: SlidingModeGains) -> None:
        self.gains = gains

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext) -> SlidingModeController:
        rot = {key: params[key] for key in ("Kp_rot", "Kv_rot", "Lambda_rot", "eta_rot")}
        gains = SlidingModeGains.from_values(
            context.robot.p,
            params.Kp,
            params.Kv,
            params.Lambda,
            params.eta,
            params.boundary_layer,
            context.robot.r,
            **rot,
        )
        return cls(gains)

    def linear_part(self) -> Controller:
        """Its PD part, U = Jᵀ[Kp e + Kv ė] + G: the switching term is bounded by η."""
        return PDController(self.gains.Kp, self.gains.Kv, self.gains.Kp.shape[0])

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        g = self.gains
        e, e_dot, J = task_error(state, ref)
        s = e_dot + ops.mul(g.Lambda, e)
        phi = g.boundary_layer
        switch = ops.where(phi == 0.0, ops.sign(s), ops.clip(s / ops.where(phi == 0.0, 1.0, phi), -1.0, 1.0))
        U_pd = ops.mul_t(J, ops.mul(g.Kp, e) + ops.mul(g.Kv, e_dot))
        U_switch = ops.mul_t(J, ops.mul(g.eta, switch))
        return ControlOutput(U_pd + U_switch + state.G, (U_pd, U_switch, s))
