"""A parallel force/position controller: a force setpoint along the wall normal, motion along it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pinforce.controllers.base import Controller, ControlOutput
from pinforce.environments.base import Environment
from pinforce.errors import InvalidGain
from pinforce.gains import as_matrix, check_gain
from pinforce.robot import KinematicState
from pinforce.trajectory import Reference


@dataclass(frozen=True)
class ForcePositionGains:
    """Gains of the force/position law, validated at construction.

    Kp: (p, p) symmetric positive semidefinite tangential stiffness [N/m];
    Kv: (p, p) symmetric positive definite tangential damping [N·s/m];
    force_setpoint: Fd > 0, the normal force to press with [N];
    force_gain: kf ≥ 0, proportional force feedback [-];
    normal_damping: Dn > 0 along the normal [N·s/m].
    """

    Kp: np.ndarray
    Kv: np.ndarray
    force_setpoint: float
    force_gain: float
    normal_damping: float

    @classmethod
    def from_values(
        cls, p: int, Kp: object, Kv: object, force_setpoint: float, force_gain: float, normal_damping: float
    ) -> ForcePositionGains:
        """Build from per-axis lists, scalars or matrices for a task space of dimension p."""
        return cls(
            as_matrix("Kp", Kp, p),
            as_matrix("Kv", Kv, p),
            float(force_setpoint),
            float(force_gain),
            float(normal_damping),
        )

    def __post_init__(self) -> None:
        p = self.Kp.shape[0]
        check_gain("Kp", self.Kp, p, definite=False)
        check_gain("Kv", self.Kv, p, definite=True)
        for name, low, strict in (
            ("force_setpoint", 0.0, True),
            ("force_gain", 0.0, False),
            ("normal_damping", 0.0, True),
        ):
            value = getattr(self, name)
            if not math.isfinite(value) or value < low or (strict and value == low):
                relation = ">" if strict else ">="
                raise InvalidGain(f"gain {name} must be a finite number {relation} {low:g}, got {value}")

    @property
    def p(self) -> int:
        return int(self.Kp.shape[0])


class ForcePositionController(Controller):
    """Parallel force/position control against a circular wall of known shape, unknown stiffness.

    With the outward normal n = (X − c)/|X − c| of the wall about centre c, the
    tangential projector S = I − n nᵀ, the measured normal force f = nᵀ F_m and
    e = Xd − X, ė = Ẋd − Ẋ:

        f_cmd = Fd + kf (Fd − f) − Dn nᵀẊ
        U     = Jᵀ [S (Kp e + Kv ė) + n f_cmd] + G

    At rest in contact the normal balance f = f_cmd gives (1 + kf)(Fd − f) = 0:
    the wall force settles at Fd whatever its stiffness; the normal part of the
    reference is ignored. The force/torque sensor is modelled as
    F_m = environment.compute_force(X, Ẋ, ref) at the *measured* state.

    Args:
        gains: the gains. environment: the sensed environment.
        center: c, the centre of the wall's circle (2,) [m].
    """

    def __init__(self, gains: ForcePositionGains, environment: Environment, center: object) -> None:
        c = np.asarray(center, dtype=float)
        if c.shape != (gains.p,):
            raise InvalidGain(f"wall centre has shape {c.shape}; expected ({gains.p},) like the gains")
        self.gains = gains
        self.environment = environment
        self.center = c
        self._eye = np.eye(gains.p)

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        g = self.gains
        d = state.X - self.center
        n = d / max(float(np.linalg.norm(d)), 1e-12)
        F_m = np.asarray(self.environment.compute_force(state.X, state.Xdot, ref), dtype=float)
        f = float(n @ F_m)
        e = ref.Xd - state.X
        e_dot = ref.Xd_dot - state.Xdot
        S = self._eye - np.outer(n, n)
        f_cmd = (
            g.force_setpoint
            + g.force_gain * (g.force_setpoint - f)
            - g.normal_damping * float(n @ state.Xdot)
        )
        JT = state.J.T
        U_motion = JT @ (S @ (g.Kp @ e + g.Kv @ e_dot))
        U_force = JT @ (n * f_cmd)
        return ControlOutput(U_motion + U_force + state.G, U_motion, U_force, state.G, f - g.force_setpoint)
