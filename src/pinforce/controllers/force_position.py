"""A parallel force/position controller: a force setpoint along the wall normal, motion along the wall."""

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
    """Parallel force/position control against a wall of known shape, unknown stiffness.

    With n the direction the tool pushes the wall along (a circular wall about
    centre c: n = (X − c)/|X − c|; a plane wall: its inward normal, constant), the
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
        center: c (p,) [m], for a circular wall; or
        normal: n (p,), any length, for a plane wall (into the solid). Give one of the two.
    """

    def __init__(
        self,
        gains: ForcePositionGains,
        environment: Environment,
        center: object | None = None,
        *,
        normal: object | None = None,
    ) -> None:
        if (center is None) == (normal is None):
            raise InvalidGain("force/position control needs the wall's centre or its normal (one of the two)")
        which, given = ("centre", center) if center is not None else ("normal", normal)
        vector = np.asarray(given, dtype=float)
        if vector.shape != (gains.p,):
            raise InvalidGain(f"wall {which} has shape {vector.shape}; expected ({gains.p},) like the gains")
        if normal is not None and not float(np.linalg.norm(vector)) > 1e-12:
            raise InvalidGain(f"wall normal must be non-zero, got {vector.tolist()}")
        self.gains = gains
        self.environment = environment
        self.center = vector if center is not None else None
        self.normal = vector / np.linalg.norm(vector) if normal is not None else None
        self._eye = np.eye(gains.p)

    def push_direction(self, X: np.ndarray) -> np.ndarray:
        """n at X: the unit vector along which the tool presses on the wall."""
        if self.normal is not None:
            return self.normal
        d = X - self.center
        return d / max(float(np.linalg.norm(d)), 1e-12)

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        g = self.gains
        n = self.push_direction(state.X)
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
