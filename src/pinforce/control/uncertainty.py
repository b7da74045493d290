"""Uncertainty and realism as decorators around a controller, so the stepping loop stays untouched.

- :func:`scaled_model`: the controller's model of the robot, with every link's
  mass and rotational inertia scaled (model error);
- :class:`ModelGravity`: the controller sees the gravity G(q) of its own model
  instead of the plant's (what a law that takes G from the state then compensates);
- :class:`NoisyMeasurement`: Gaussian noise on the measured q and q̇;
- :class:`Delayed`: the controller acts on the measurement of ``steps`` control
  periods ago;
- :class:`Saturated`: the command is clipped to ±limit per joint.

Noise and delay act at control instants: use them with a control period
(``simulate(..., control_period=...)`` calls the controller once per period).
The decorators compose, innermost first: model error, noise, delay, saturation.
``KEYS`` declares the scenario's ``[uncertainty]`` table.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinforce import ops
from pinforce.control.base import Controller, ControllerDecorator, ControlOutput
from pinforce.errors import PinforceError
from pinforce.robot.model import KinematicState, Robot
from pinforce.schema import Key
from pinforce.world.trajectories.base import Reference

KEYS = (
    Key(
        "mass_scale",
        "number",
        1.0,
        "",
        "the controller's model: masses and inertias x this",
        minimum=0.0,
        exclusive=True,
        maximum=100.0,
    ),
    Key(
        "torque_limit",
        "number",
        0.0,
        "N·m",
        "actuator limit on every joint; 0 for none",
        minimum=0.0,
        maximum=1e6,
    ),
    Key("use_effort_limits", "bool", False, doc="clip at the URDF's effort limits"),
    Key(
        "noise_q",
        "number",
        0.0,
        "rad",
        "standard deviation of the noise on the measured q",
        minimum=0.0,
        maximum=10.0,
    ),
    Key(
        "noise_v",
        "number",
        0.0,
        "rad/s",
        "standard deviation of the noise on the measured q̇",
        minimum=0.0,
        maximum=1e3,
    ),
    Key("delay_steps", "integer", 0, "control periods", "measurement delay", minimum=0, maximum=100000),
    Key("seed", "integer", 0, doc="seed of the measurement noise", minimum=0),
)


def scaled_model(robot: Robot, mass_scale: float) -> Robot:
    """A copy of ``robot`` whose link masses and inertias are ``mass_scale`` times the plant's.

    Each body's spatial inertia (mass, centre of mass, rotational inertia about
    it) becomes (s m, c, s I): the kinematics are unchanged, M, H and G scale by s.
    """
    if not (np.isfinite(mass_scale) and mass_scale > 0.0):
        raise PinforceError(f"mass scale must be a positive number, got {mass_scale}")
    model = pin.Model(robot.model)
    for i in range(model.njoints):
        inertia = model.inertias[i]
        model.inertias[i] = pin.Inertia(
            mass_scale * inertia.mass, inertia.lever.copy(), mass_scale * inertia.inertia
        )
    name = robot.name if mass_scale == 1.0 else f"{robot.name} (masses x{mass_scale:g})"
    return Robot(model, robot.end_effector, robot.task_axes, name=name, rotation_axes=robot.rotation_axes)


class ModelGravity(ControllerDecorator):
    """The controller sees G(q) of its own model in the state, instead of the plant's.

    A law that compensates gravity with the state's G then compensates its model's
    gravity; a law that computes G from its own model is unaffected.
    """

    def __init__(self, inner: Controller, model: Robot) -> None:
        super().__init__(inner)
        self.model = model

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        return self.inner.compute(state._replace(G=self.model.gravity(state.q)), ref)


class NoisyMeasurement(ControllerDecorator):
    """The controller sees q + N(0, σq²) and q̇ + N(0, σv²), independent per joint and sample.

    Kinematics (X, Ẋ, J, G) are recomputed at the noisy measurement with
    ``model``, a robot of the controller's own (never the plant's data).

    Args:
        sigma_q: standard deviation on q [rad]. sigma_v: on q̇ [rad/s].
        seed: seed of the noise generator (same seed, same noise).
    """

    def __init__(self, inner: Controller, model: Robot, sigma_q: float, sigma_v: float, seed: int) -> None:
        if not (sigma_q >= 0.0 and sigma_v >= 0.0):
            raise PinforceError(f"noise levels must be >= 0, got sigma_q = {sigma_q}, sigma_v = {sigma_v}")
        super().__init__(inner)
        self.model = model
        self.sigma_q = float(sigma_q)
        self.sigma_v = float(sigma_v)
        self.rng = np.random.default_rng(seed)

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        """One draw z of nq + n standard normals per call (the same numbers as nq, then n); on the
        compiled backend z is the generator's own draw for that call, computed ahead."""
        nq = self.model.model.nq
        z = self.rng.standard_normal(nq + self.model.n)
        q = state.q + self.sigma_q * z[:nq]
        v = state.v + self.sigma_v * z[nq:]
        return self.inner.compute(self.model.update(q, v), ref)


class Delayed(ControllerDecorator):
    """The controller computes from the state measured ``steps`` calls (control periods) ago.

    A delay line (its :attr:`STATE`, ``line`` (steps, nq + n)) holds the last ``steps``
    measurements (q, q̇), oldest first, and the start (q0, 0) until as many exist; each call
    takes the oldest out and puts the new one in (:func:`pinforce.ops.shift`). The delayed
    kinematic state is computed again at the delayed measurement by ``robot`` (the plant's
    model, with data of its own): the same numbers the plant computed then. The reference is
    the current one: the controller knows the time, only its measurement is late.
    """

    STATE = ("line",)

    def __init__(self, inner: Controller, steps: int, robot: Robot, q0: np.ndarray) -> None:
        if steps < 0:
            raise PinforceError(f"delay must be a whole number of control periods >= 0, got {steps}")
        super().__init__(inner)
        self.steps, self.robot = int(steps), robot
        self.line = np.tile(np.concatenate((q0, np.zeros(robot.n))), (self.steps, 1))

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        if not self.steps:
            return self.inner.compute(state, ref)
        oldest, self.line = ops.shift(self.line, ops.concatenate((state.q, state.v)))
        nq = self.robot.model.nq
        return self.inner.compute(self.robot.update(oldest[:nq], oldest[nq:]), ref)


class Saturated(ControllerDecorator):
    """Actuator torque limits: U is clipped to [−limit, limit] per joint.

    The recorded U is the clipped one; the time saturated is the share of
    samples where some |Uᵢ| reaches its limit (:func:`saturated_fraction`).

    Args:
        limits: (n,) [N·m], positive.
    """

    def __init__(self, inner: Controller, limits: np.ndarray) -> None:
        limits = np.asarray(limits, dtype=float)
        if limits.ndim != 1 or not np.all(limits > 0.0):
            raise PinforceError(
                f"torque limits must be positive numbers, one per joint, got {limits.tolist()}"
            )
        super().__init__(inner)
        self.limits = limits

    @property
    def label(self) -> str:
        return f"{self.inner.label}, saturated"

    def torque_limits(self) -> np.ndarray:
        return self.limits

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        out = self.inner.compute(state, ref)
        return out._replace(U=ops.clip(out.U, -self.limits, self.limits))


def saturated_fraction(U: np.ndarray, limits: np.ndarray | None) -> float:
    """Share of samples (rows of U, (N, n) [N·m]) where some |Uᵢ| is at its limit (n,) [N·m]."""
    if limits is None or len(U) == 0:
        return 0.0
    at_limit = np.abs(U) >= np.asarray(limits) * (1.0 - 1e-9)
    return float(np.mean(at_limit.any(axis=1)))
