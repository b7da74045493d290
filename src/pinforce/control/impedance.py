"""Task-space impedance control with inertia shaping (operational-space style)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinforce import ops
from pinforce.context import ControllerContext
from pinforce.control.base import CONTROLLERS, Controller, ControlOutput, Precondition, Term
from pinforce.control.gains import KP, KP_ROT, KV, KV_ROT, padded, stiffness_condition, task_gain
from pinforce.control.task import task_acceleration, task_error
from pinforce.errors import InvalidGain
from pinforce.matrices import check_gain
from pinforce.robot.model import KinematicState, Robot
from pinforce.schema import Key, Params
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference


@dataclass(frozen=True)
class ImpedanceGains:
    """The target impedance Md ë + Dd ė + Kd e = F, validated at construction.

    Kd: (p, p) symmetric positive semidefinite stiffness [N/m]; Dd: (p, p)
    symmetric positive definite damping [N·s/m]; Md: (p, p) symmetric positive
    definite apparent inertia [kg].
    """

    Kd: np.ndarray
    Dd: np.ndarray
    Md: np.ndarray

    @classmethod
    def from_values(
        cls, p: int, stiffness: object, damping: object, inertia: object, r: int = 0, **rot: object
    ) -> ImpedanceGains:
        """Build from per-axis lists, scalars or matrices for a task of p position and r rotation rows
        (:func:`~pinforce.control.gains.task_gain`; ``rot`` holds Kp_rot, Kv_rot, inertia_rot)."""
        return cls(  # named by their keys (Kp, Kv, inertia and their _rot), which messages name
            task_gain("Kp", stiffness, rot.get("Kp_rot", []), p, r),
            task_gain("Kv", damping, rot.get("Kv_rot", []), p, r),
            task_gain("inertia", inertia, rot.get("inertia_rot", []), p, r),
        )

    def __post_init__(self) -> None:
        p = self.Kd.shape[0]
        check_gain("Kd", self.Kd, p, definite=False)
        check_gain("Dd", self.Dd, p, definite=True)
        check_gain("Md", self.Md, p, definite=True)

    @property
    def p(self) -> int:
        return int(self.Kd.shape[0])


@CONTROLLERS.register("impedance")
class ImpedanceController(Controller):
    """Impedance control with inertia shaping, from the controller's model M, H, G and J̇q̇.

    With e = Xd − X, ė = Ẋd − Ẋ, the task-space inertia Λx = (J M⁻¹ Jᵀ)⁻¹ and
    the measured contact force F_m (zero without force feedback):

        a  = Ẍd + Md⁻¹ (Kd e + Dd ė − F_m)
        U  = Jᵀ [Λx (a − J̇q̇) + F_m] + H + G

    With an exact model, (1) and (4) give Ẍ = a, i.e. the closed loop is the
    target impedance Md ë + Dd ė + Kd e = F: at rest against a wall, F = Kd e.
    Without force feedback the arm's own Λx replaces Md in contact.

    On a pose task e, ė, J and Ẍd have the rotation rows too, Λx is the 6-D
    operational-space inertia, and F_m has zero torque rows.

    Precondition: against a passive environment (a wall) the target impedance is
    passive and needs nothing beyond Kd ≥ 0, Dd > 0, Md > 0. Under force model (7),
    F = (Ke + ΔKe) e and the closed loop becomes Md ë + Dd ė + (Kd − Ke − ΔKe) e = 0,
    stable if and only if Kd − Ke − ΔKe is positive definite: the matrix of
    condition (10), with this law's own reason.

    Args:
        gains: the target impedance.
        model: the controller's model of the robot (its own Pinocchio data; with
            model error, scaled masses). Kinematics J, X come from the state.
        environment: if given, the force/torque sensor model: F_m =
            environment.compute_force(X, Ẋ, ref) at the *measured* state.
    """

    title = "impedance control"
    KEYS = (
        KP,
        KV,
        Key(
            "inertia",
            "gain",
            1.0,
            "kg",
            "target apparent inertia Md",
            minimum=0.0,
            exclusive=True,
            maximum=1e6,
        ),
        Key("force_feedback", "bool", True, doc="measure F (sensor model) to shape the inertia in contact"),
        KP_ROT,
        KV_ROT,
        Key(
            "inertia_rot",
            "gain",
            [],
            "kg·m²",
            "target rotational inertia of a pose task",
            minimum=0.0,
            exclusive=True,
            maximum=1e6,
        ),
    )
    TERMS = (
        Term("U_task", "N·m", "Jᵀ[Λx (a − J̇q̇) + F_m], the task-space command"),
        Term("H", "N·m", "H(q, q̇), the Coriolis and centrifugal compensation"),
    )

    def __init__(self, gains: ImpedanceGains, model: Robot, environment: Environment | None = None) -> None:
        if gains.p != model.task_dim:
            raise InvalidGain(
                f"impedance gains are {gains.p}x{gains.p} but the task space has {model.task_dim} rows"
            )
        self.gains = gains
        self.model = model
        self.environment = environment
        self.Md_inv = np.linalg.inv(gains.Md)  # a parameter too: a sweep over Md sets both

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext) -> ImpedanceController:
        robot = context.robot
        rot = {key: params[key] for key in ("Kp_rot", "Kv_rot", "inertia_rot")}
        gains = ImpedanceGains.from_values(robot.p, params.Kp, params.Kv, params.inertia, robot.r, **rot)
        return cls(gains, context.model, context.environment if params.force_feedback else None)

    def preconditions(self, environment: Environment) -> list[Precondition]:
        """None against a passive environment; Kd − Ke − ΔKe > 0 against one that is not (model (7))."""
        if environment.passive:
            return []
        size = self.gains.p
        K = self.gains.Kd - padded(environment.Ke, size) - padded(environment.delta_Ke, size)
        return [
            stiffness_condition(
                "impedance_stiffness",
                "the impedance condition Kd - Ke - dKe > 0",
                K,
                "Kd - Ke - dKe",
                "raise Kp (the target stiffness Kd)",
            )
        ]

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        g, model = self.gains, self.model
        q, v = state.q, state.v
        e, e_dot, J = task_error(state, ref)
        F_m = self.measured_force(state, ref)
        Lambda_x = ops.inv(ops.mul(J, model.solve_mass(q, J.T)))  # (J M⁻¹ Jᵀ)⁻¹
        a = task_acceleration(ref, state) + ops.mul(
            self.Md_inv, ops.mul(g.Kd, e) + ops.mul(g.Dd, e_dot) - F_m
        )
        Fx = ops.mul(Lambda_x, a - model.task_bias_acceleration(q, v)) + F_m
        G = model.gravity(q)
        H = model.nonlinear_effects(q, v) - G
        U_task = ops.mul_t(J, Fx)
        return ControlOutput(U_task + H + G, (U_task, H))

    def measured_force(self, state: KinematicState, ref: Reference) -> np.ndarray:
        """F_m (p + r,) [N]: the environment's force on the position rows, zero on a pose task's
        rotation rows; zero without force feedback."""
        p, rows = self.model.p, self.gains.p
        if self.environment is None:
            return np.zeros(rows)
        F = self.environment.compute_force(state.X, state.Xdot, ref)
        return F if rows == p else ops.concatenate((F, np.zeros(rows - p)))
