"""A parallel force/position controller: a force setpoint along the wall normal, motion along the wall."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pinforce import ops
from pinforce.context import ControllerContext
from pinforce.control.base import CONTROLLERS, Controller, ControlOutput, Term
from pinforce.control.gains import KP, KP_ROT, KV, KV_ROT, task_gain
from pinforce.control.task import task_error
from pinforce.errors import InvalidGain, PinforceError
from pinforce.matrices import check_gain
from pinforce.robot.model import KinematicState
from pinforce.schema import Key, Params
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference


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
        cls,
        p: int,
        Kp: object,
        Kv: object,
        force_setpoint: float,
        force_gain: float,
        normal_damping: float,
        r: int = 0,
        **rot: object,
    ) -> ForcePositionGains:
        """Build from per-axis lists, scalars or matrices for a task of p position and r rotation rows
        (:func:`~pinforce.control.gains.task_gain`; ``rot`` holds Kp_rot, Kv_rot)."""
        return cls(
            task_gain("Kp", Kp, rot.get("Kp_rot", []), p, r),
            task_gain("Kv", Kv, rot.get("Kv_rot", []), p, r),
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


@CONTROLLERS.register("force-position")
class ForcePositionController(Controller):
    """Parallel force/position control against a wall of known shape, unknown stiffness.

    With n the direction the tool pushes the wall along (minus the surface's normal
    out of the solid, :meth:`Environment.normal`: radial for a circular wall, constant
    for a plane), the tangential projector S = I − n nᵀ, the measured normal force
    f = nᵀ F_m and e = Xd − X, ė = Ẋd − Ẋ:

        f_cmd = Fd + kf (Fd − f) − Dn nᵀẊ
        U     = Jᵀ [S (Kp e + Kv ė) + n f_cmd] + G

    At rest in contact the normal balance f = f_cmd gives (1 + kf)(Fd − f) = 0:
    the wall force settles at Fd whatever its stiffness; the normal part of the
    reference is ignored. On a pose task S is the identity on the rotation rows, n zero
    there: the orientation is held by Kp e + Kv ė while the force acts along the
    normal. The force/torque sensor is modelled as
    F_m = environment.compute_force(X, Ẋ, ref) at the *measured* state. It declares
    no stability precondition (no proof of it is known to pinforce here).

    Args:
        gains: the gains. environment: the sensed environment; it must have a surface normal.
    """

    title = "force/position control"
    KEYS = (
        KP,
        KV,
        Key(
            "force_setpoint",
            "number",
            5.0,
            "N",
            "normal force Fd to press with",
            minimum=0.0,
            exclusive=True,
            maximum=1e5,
        ),
        Key("force_gain", "number", 9.0, "", "proportional force feedback kf", minimum=0.0, maximum=1e3),
        Key(
            "normal_damping",
            "number",
            100.0,
            "N·s/m",
            "damping Dn along the normal",
            minimum=0.0,
            exclusive=True,
            maximum=1e7,
        ),
        KP_ROT,
        KV_ROT,
    )
    TERMS = (
        Term("U_motion", "N·m", "Jᵀ S (Kp e + Kv ė), motion along the surface"),
        Term("U_force", "N·m", "Jᵀ n f_cmd, the force command along the normal"),
        Term("force_error", "N", "f − Fd, the measured normal force minus its setpoint", "1"),
    )

    def __init__(self, gains: ForcePositionGains, environment: Environment) -> None:
        p = environment.p
        if p > gains.p:
            raise InvalidGain(f"the environment is {p}-dimensional but the gains are for p = {gains.p}")
        if environment.normal(np.zeros(p)) is None:
            raise PinforceError(
                f"force/position control needs a surface to press on, and the environment "
                f"'{environment.title}' has none; use a wall"
            )
        self.gains = gains
        self.environment = environment
        self._eye = np.eye(gains.p)
        self._p = p  # the position rows, where the wall acts

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext) -> ForcePositionController:
        gains = ForcePositionGains.from_values(
            context.robot.p,
            params.Kp,
            params.Kv,
            params.force_setpoint,
            params.force_gain,
            params.normal_damping,
            context.robot.r,
            Kp_rot=params.Kp_rot,
            Kv_rot=params.Kv_rot,
        )
        return cls(gains, context.environment)

    def force_target(self) -> float:
        return self.gains.force_setpoint

    def push_direction(self, X: np.ndarray) -> np.ndarray:
        """n at X: the unit vector along which the tool presses on the wall."""
        return -self.environment.normal(X)  # type: ignore[operator]

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        g = self.gains
        normal = self.push_direction(state.X)
        F_m = self.environment.compute_force(state.X, state.Xdot, ref)
        f = ops.dot(normal, F_m)
        e, e_dot, J = task_error(state, ref)
        n = normal if g.p == self._p else ops.concatenate((normal, np.zeros(g.p - self._p)))
        S = self._eye - ops.outer(n, n)
        f_cmd = (
            g.force_setpoint
            + g.force_gain * (g.force_setpoint - f)
            - g.normal_damping * ops.dot(normal, state.Xdot)
        )
        U_motion = ops.mul_t(J, ops.mul(S, ops.mul(g.Kp, e) + ops.mul(g.Kv, e_dot)))
        U_force = ops.mul_t(J, n * f_cmd)
        return ControlOutput(U_motion + U_force + state.G, (U_motion, U_force, f - g.force_setpoint))
