"""The Franka plant: the law's torques to an FR3 or a Panda over libfranka; one step is one 1 ms cycle.

Per cycle k, with the state read by ``readOnce`` (q_k, q̇_k) and the law's command U_k (n,) [N·m]:

    τ_k = U_k − G(q_k)          the torque sent; the robot adds gravity itself, G from pinforce's model
    τ_k = hold(q_k, q̇_k)        instead, in shadow mode (U_k only recorded; :mod:`.hold`)

checked by the safety supervisor (:mod:`.supervisor`) with the state, the tool's position, the contact
force and the law's compute time, then written (``writeOnce``); the next state is the measurement.

Start: the robot is reached within 5 s, found idle, and its first state checked against the scenario's
start q0 (``start_tolerance``) before any torque is sent. End: a trip, an error of the robot, Ctrl-C or
SIGTERM, or the run's end; each is the orderly stop of :mod:`.hold`, then the connection is closed.
A trip raises :class:`~pinforce.errors.SupervisorStop` (exit status 4) once the arm is stopped.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import pinocchio as pin

from pinforce import signals
from pinforce.errors import PinforceError, SupervisorStop
from pinforce.plants.base import PLANTS, Measurement, Plant
from pinforce.plants.franka import hold, supervisor
from pinforce.plants.franka.connection import RobotError, connect, pylibfranka, recover
from pinforce.plants.franka.timing import CycleTimes
from pinforce.schema import REQUIRED, Key, Params

if TYPE_CHECKING:
    from pinforce.context import ControllerContext
    from pinforce.robot.model import Robot

CYCLE = 1e-3  # [s], libfranka's control period
JOINTS = 7


@PLANTS.register("franka")
class FrankaPlant(Plant):
    """A Franka arm (or franky-sim on loopback) under torque control, checked by the supervisor."""

    KEYS: ClassVar[tuple[Key, ...]] = (
        Key("host", "string", REQUIRED, "", "the robot's address, or its simulator's; --robot overrides it"),
        Key("realtime", "bool", True, "", "libfranka enforces a real-time kernel (false: a simulator only)"),
        Key("start_tolerance", "number", 0.05, "rad", "largest |q − q0| of the first state", 0.0, True),
        Key("shadow", "bool", False, "", "send only a hold; the law's commands are computed and recorded"),
        *hold.KEYS,
        *supervisor.KEYS,
    )
    title: ClassVar[str] = "a Franka arm over libfranka"

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext) -> FrankaPlant:
        return cls(params, context.robot)

    def __init__(self, params: Params, robot: Robot) -> None:
        if robot.n != JOINTS:
            raise PinforceError(f"a Franka arm has {JOINTS} joints; the scenario's robot has {robot.n}")
        lower, upper = robot.position_limits
        limits = supervisor.Limits.from_params(params, lower, upper)
        self.params, self.robot, self.shadow = params, robot, bool(params["shadow"])
        self.data = robot.model.createData()  # the plant's own: the law's robot keeps its data
        self.supervisor = supervisor.Supervisor(limits)
        self.law_supervisor = supervisor.Supervisor(limits)  # the law's commands, in shadow mode
        K, D = (np.array(params[k], dtype=float) for k in ("hold_stiffness", "hold_damping"))
        self.hold = hold.Hold(K, D, limits.torque, limits.torque_rate * CYCLE)
        self.timing = CycleTimes(limits.deadline)
        self.trip: supervisor.Trip | None = None
        self.law_trip: supervisor.Trip | None = None  # the first limit the law would have broken (shadow)
        self.stopped: hold.Stopped | None = None
        self.mode_after: str | None = None
        self._franka: Any = None
        self._robot: Any = None  # pylibfranka.Robot
        self._control: Any = None  # its active torque control
        self._state: Any = None  # the last state read
        self._read_at: float | None = None  # [s], perf_counter when it was read
        self._t0 = 0.0
        self._q_hold = np.zeros(JOINTS)

    def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
        """Connect, check the first state against q0 (nq,) [rad], start torque control; the first state."""
        self._franka = pylibfranka()
        host = self.params["host"]
        self._robot = connect(host, self.params["realtime"])
        q = np.array(self._robot.read_once().q)
        off = np.abs(q - q0)
        if not off.max() <= self.params["start_tolerance"]:
            i = int(np.argmax(off))
            raise RobotError(
                f"the arm at {host} is {off[i]:.3g} rad from the scenario's start at joint {i + 1} "
                f"(tolerance {self.params['start_tolerance']:g} rad); bring it to "
                f"q0 = {np.round(q0, 4).tolist()} first"
            )
        self._q_hold = q
        self._control = self._robot.start_torque_control()
        state, _ = self._control.readOnce()
        self._t0 = state.time.to_sec()
        return self._read(state, 0.0)

    def step(self, U: np.ndarray, period: float) -> Measurement:
        """Check and send the cycle's torque for U (n,) [N·m]; the next state. ``period`` must be 1 ms."""
        compute = time.perf_counter() - (self._read_at or 0.0)
        self.timing.computed(compute)
        if abs(period - CYCLE) > 1e-12:
            raise PinforceError("a Franka's control period is 1 ms; set simulation.control_period = 1e-3 s")
        state = self._state
        q, v = np.array(state.q), np.array(state.dq)
        G = pin.computeGeneralizedGravity(self.robot.model, self.data, q).copy()
        pin.forwardKinematics(self.robot.model, self.data, q)
        tool = pin.updateFramePlacement(self.robot.model, self.data, self.robot.frame_id).translation
        force = -np.array(state.O_F_ext_hat_K[:3])  # the tool's force on the world [N], the robot's estimate
        U = np.asarray(U, dtype=float)
        if self.shadow:
            would = self.law_supervisor.check(q, v, tool, force, U, U - G, CYCLE, 0.0)
            self.law_trip = self.law_trip or would
            sent = self.hold.torque(q, v, self._q_hold, self.supervisor.last_sent)
            total = sent + G
        else:
            sent, total = U - G, U
        trip = self.supervisor.check(q, v, tool, force, total, sent, CYCLE, compute)
        if trip is not None:
            self.trip = trip
            self.close()
            raise SupervisorStop(f"stopped by the safety supervisor ({trip.limit}): {trip.message}")
        try:
            self._control.writeOnce(self._franka.Torques(sent.tolist()))
            state, _ = self._control.readOnce()
        except (self._franka.ControlException, self._franka.NetworkException) as exc:
            self._control = None  # libfranka ended the motion itself
            self.close()
            raise SupervisorStop(f"the robot stopped the motion: {' '.join(str(exc).split())}") from None
        return self._read(state, state.time.to_sec() - self._t0)

    def _read(self, state: Any, t: float) -> Measurement:
        """Keep ``state`` (read at t [s] of the robot's clock from the start) for the next step."""
        now = time.perf_counter()
        step = state.time.to_sec() - self._state.time.to_sec() if self._state is not None else 0.0
        self.timing.read(now, self._read_at, step, float(state.control_command_success_rate))
        self._state, self._read_at = state, now
        F = -np.array(state.O_F_ext_hat_K[:3])[self.robot.axes]
        return Measurement(t, np.array(state.q), np.array(state.dq), F)

    def close(self) -> None:
        """The orderly stop if torque control is on (signals wait meanwhile), a reflex cleared, the
        connection closed. Called once a run ends, however it ends; again, it does nothing."""
        with signals.held():
            if self._control is not None:
                control, self._control = self._control, None
                p = self.params
                self.stopped = hold.stop(
                    self._franka, control, self._state, self.hold, self.supervisor.last_sent,
                    p["stop_cycles"], p["still_speed"],
                )  # fmt: skip
            if self._robot is not None:
                robot, self._robot = self._robot, None
                try:
                    self.mode_after = recover(robot)
                finally:
                    del robot  # pylibfranka closes the connection

    def summary(self) -> dict[str, Any]:
        """The plant's keys of summary.json: host, shadow, timing, the trip, the stop, the robot's mode."""
        trip = self.trip or None
        return {
            "plant": self.type_name,
            "robot_host": self.params["host"],
            "shadow": self.shadow,
            "contact_force_source": "the robot's external-wrench estimate (O_F_ext_hat_K)",
            "timing": self.timing.summary(),
            "supervisor_trip": trip._asdict() if trip else None,
            "shadow_law_trip": self.law_trip._asdict() if self.law_trip else None,
            "orderly_stop": self.stopped._asdict() if self.stopped else None,
            "robot_mode_after": self.mode_after,
        }
