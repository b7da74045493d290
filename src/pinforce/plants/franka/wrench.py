"""The contact force from measured joint torques, where the robot does not estimate it.

A Franka reports its own estimate of the external wrench (``O_F_ext_hat_K``); the simulator
franky-sim leaves it zero and reports as τ_J the torque it applies. This module estimates
the torque of the contact on the arm with a generalised-momentum observer (De Luca &
Mattone, ICRA 2003), which needs no joint acceleration:

    p = (M(q) + A) q̇                                              momentum [N·m·s]
    r(t) = K_O [ p(t) − p(0) − ∫₀ᵗ (τ_link + Cᵀ(q, q̇) q̇ − G(q) + r) ds ]     (n,) [N·m]
    ṙ = K_O (τ_ext − r)                                            a first-order lag of τ_ext

with C Pinocchio's Coriolis matrix (Ṁ = C + Cᵀ), K_O [1/s] the observer's gain, and
τ_link the torque at the links. On a real arm τ_J is measured at the links, τ_link = τ_J;
a simulator that reports its motors' torque has drive losses between them:

    τ_link = τ_J − D q̇ − f_c tanh(q̇ / v_s),   armature A = diag(a) in the momentum,

(``armature`` a, ``damping`` D, ``coulomb`` f_c [N·m], ``slip_speed`` v_s [rad/s]; franky-sim's
MJCF values by :func:`pinforce.plants.franka.model.drive_losses`, docs/real-arm.md). At rest
(q̇ = 0) r settles to τ_ext = G(q) − τ_link: the estimate is F = (Jᵀ)⁺ (τ_measured − model torques), and
a dry friction that holds part of the load is not seen, an error up to |(Jᵀ)⁺ f_c|.

The contact force follows from model (1), where the tool's force F on the environment acts on
the arm as τ_ext = −Jᵀ F:

    F = −(Jᵀ)⁺ τ_ext      (least squares; J (3, n) for a point contact at the frame,
                            (6, n) for a wrench [F; moment about the frame])

Discretely, per period h with τ held over it: the integral takes τ and r of the period's
start and the trapezoid of Cᵀq̇ − G; K_O h < 2 keeps it stable.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pinocchio as pin

from pinforce.errors import PinforceError
from pinforce.schema import Key, Params

if TYPE_CHECKING:
    from pinforce.robot.model import Robot

KEYS = (
    Key(
        "gain",
        "number",
        50.0,
        "1/s",
        "the observer's bandwidth K_O (time constant 1/K_O)",
        minimum=0.0,
        exclusive=True,
        maximum=1e4,
    ),
    Key(
        "armature",
        "vector",
        [],
        "kg·m²",
        "drive inertia per joint added to M (empty: none, a real arm)",
        minimum=0.0,
        maximum=100.0,
    ),
    Key(
        "damping",
        "vector",
        [],
        "N·m·s/rad",
        "viscous drive loss per joint (empty: none)",
        minimum=0.0,
        maximum=1e3,
    ),
    Key(
        "coulomb", "vector", [], "N·m", "Coulomb drive loss per joint (empty: none)", minimum=0.0, maximum=1e3
    ),
    Key(
        "slip_speed",
        "number",
        0.01,
        "rad/s",
        "regularisation of the Coulomb loss",
        minimum=0.0,
        exclusive=True,
        maximum=10.0,
    ),
    Key(
        "contact",
        "string",
        "point",
        doc="point: a force at the frame; wrench: force and moment",
        choices=("point", "wrench"),
    ),
)


class ContactEstimate(NamedTuple):
    """One estimate: τ_ext (n,) [N·m] on the arm, the force F (3,) [N] the tool exerts on the
    environment (world axes), and the moment (3,) [N·m] about the frame (zeros for a point contact)."""

    tau_ext: np.ndarray
    force: np.ndarray
    moment: np.ndarray


def _per_joint(name: str, values: list[float], n: int) -> np.ndarray:
    if not values:
        return np.zeros(n)
    if len(values) != n:
        raise PinforceError(f"the force estimate's {name} has {len(values)} entries; the arm has {n} joints")
    return np.array(values, dtype=float)


class MomentumObserver:
    """The observer of τ_ext on one robot model and its force at ``frame`` (the end effector by default).

    It keeps its own Pinocchio data, so the law's data are untouched. Call :meth:`start` at the
    first measurement, then :meth:`update` once per period."""

    def __init__(self, robot: Robot, params: Params, frame: str = "") -> None:
        model = robot.model
        n = model.nv
        self.model, self.data = model, model.createData()
        self.frame_id = model.getFrameId(frame or robot.end_effector)
        self.K_O = float(params.gain)
        self.armature = _per_joint("armature", list(params.armature), n)
        self.damping = _per_joint("damping", list(params.damping), n)
        self.coulomb = _per_joint("coulomb", list(params.coulomb), n)
        self.slip_speed = float(params.slip_speed)
        self.rows = slice(0, 6) if params.contact == "wrench" else slice(0, 3)
        self.r = np.zeros(n)
        self._p0 = np.zeros(n)
        self._integral = np.zeros(n)
        self._beta = np.zeros(n)
        self._v = np.zeros(n)  # q̇ at the last measurement

    def momentum(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """p = (M(q) + A) q̇ (n,) [N·m·s]."""
        M = pin.crba(self.model, self.data, q)
        M = np.triu(M) + np.triu(M, 1).T
        return M @ v + self.armature * v

    def _beta_of(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Cᵀ(q, q̇) q̇ − G(q) (n,) [N·m]."""
        C = pin.computeCoriolisMatrix(self.model, self.data, q, v)
        return C.T @ v - pin.computeGeneralizedGravity(self.model, self.data, q)

    def link_torque(self, tau: np.ndarray, v: np.ndarray) -> np.ndarray:
        """τ_link = τ_J − D q̇ − f_c tanh(q̇ / v_s) (n,) [N·m]."""
        return tau - self.damping * v - self.coulomb * np.tanh(v / self.slip_speed)

    def start(self, q: np.ndarray, v: np.ndarray) -> None:
        """Begin at the first measurement: r = 0, the integral empty."""
        self.r = np.zeros(self.model.nv)
        self._p0 = self.momentum(q, v)
        self._integral = np.zeros(self.model.nv)
        self._beta = self._beta_of(q, v)
        self._v = np.array(v, dtype=float)

    def update(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, period: float) -> np.ndarray:
        """τ_ext's estimate r (n,) [N·m] at the measurement (q, q̇) that ends a period [s] over which
        the joint torque τ_J (n,) [N·m] was held (drive losses at the period's mean q̇)."""
        beta = self._beta_of(q, v)
        drive = self.link_torque(np.asarray(tau, dtype=float), 0.5 * (v + self._v))
        self._integral += period * (drive + 0.5 * (self._beta + beta) + self.r)
        self._beta, self._v = beta, np.array(v, dtype=float)
        self.r = self.K_O * (self.momentum(q, v) - self._p0 - self._integral)
        return self.r

    def contact(self, q: np.ndarray, tau_ext: np.ndarray) -> ContactEstimate:
        """F (and the moment) the tool exerts: [F; m] = −(J_rowsᵀ)⁺ τ_ext, J world-aligned at the frame."""
        J = pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, pin.LOCAL_WORLD_ALIGNED)[
            self.rows
        ]
        W = -np.linalg.lstsq(J.T, tau_ext, rcond=None)[0]
        moment = W[3:] if W.shape[0] == 6 else np.zeros(3)
        return ContactEstimate(np.array(tau_ext, copy=True), W[:3].copy(), moment.copy())
