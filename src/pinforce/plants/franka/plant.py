"""The Franka plant: the law's torques to an FR3 or a Panda over libfranka; one step is one 1 ms cycle.

Per cycle k, with the state read by ``readOnce`` (q_k, q̇_k) and the law's command U_k (n,) [N·m]:

    τ_k = U_k − G(q_k)          the torque sent; the robot adds gravity itself, G from pinforce's model
    τ_k = τ_h + w_k (U_k − G(q_k) − τ_h),  w_k = (k + 1)/N,  for the first N = handover_time/h cycles
                                the handover from τ_h, the last torque sent before (the approach's hold,
                                or 0), so that the law's first command is no jump of the torque rate
    τ_k = hold(q_k, q̇_k)        instead, in shadow mode (U_k only recorded; :mod:`.hold`)

checked by the safety supervisor (:mod:`.supervisor`) with the state, the tool's position, the contact
force and the law's compute time, then written (``writeOnce``); the next state is the measurement.

Start, before any torque: the robot is reached within 5 s and found idle, the scenario's robot is
checked to be it (7 joints, the first state inside its URDF limits) and the start posture q0 inside
those limits. Torque control begins; if the arm is more than ``start_tolerance`` from q0, the move of
:mod:`.approach` brings it there and lets it settle, every command through the supervisor; then the
scenario's time starts (t = 0). End: a trip, an error of the robot, Ctrl-C or SIGTERM, or the run's
end; each is the orderly stop of :mod:`.hold`, then the connection is closed. A trip raises
:class:`~pinforce.errors.SupervisorStop` (exit status 4) once the arm is stopped.

The contact force F (the tool's on the world) is the robot's estimate of the external wrench, F =
−O_F_ext_hat_K[:3] (``force_source = "robot"``), or pinforce's own from the measured joint torques τ_J
(``"joint_torques"``, :mod:`.wrench`, its drive losses the ``force_*`` keys) for a simulator that leaves
the robot's zero; ``"franky_sim"``: the latter with franky-sim's MJCF's (:func:`.model.drive_losses`).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import pinocchio as pin

from pinforce import signals
from pinforce.errors import PinforceError, SupervisorStop
from pinforce.plants.base import LAW, PLANTS, Measurement, Plant
from pinforce.plants.franka import approach, checks, hold, supervisor, wrench
from pinforce.plants.franka.connection import RobotError, connect, pylibfranka, recover
from pinforce.plants.franka.timing import CycleTimes
from pinforce.schema import REQUIRED, Key, Params

if TYPE_CHECKING:
    from pinforce.context import ControllerContext
    from pinforce.robot.model import Robot

CYCLE = 1e-3  # [s], libfranka's control period
JOINTS = 7
FORCE_SOURCES = ("robot", "joint_torques", "franky_sim")
LOSSES = ("armature", "damping", "coulomb")  # the force estimate's drive losses (:mod:`.wrench`)


def prefixed(prefix: str, keys: tuple[Key, ...]) -> tuple[Key, ...]:
    """``keys`` of another module as keys ``<prefix>_<name>`` of the ``[plant]`` table."""
    return tuple(dataclasses.replace(k, name=f"{prefix}_{k.name}") for k in keys)


def unprefixed(prefix: str, params: Params, keys: tuple[Key, ...]) -> Params:
    """The values of :func:`prefixed` keys under their own names, for the module that declares them."""
    return Params({k.name: params[f"{prefix}_{k.name}"] for k in keys})


@PLANTS.register("franka")
class FrankaPlant(Plant):
    """A Franka arm (or franky-sim on loopback) under torque control, checked by the supervisor."""

    KEYS: ClassVar[tuple[Key, ...]] = (
        Key("host", "string", REQUIRED, "", "the robot's address, or its simulator's; --robot overrides it"),
        Key("realtime", "bool", True, "", "libfranka enforces a real-time kernel (false: a simulator only)"),
        Key("start_tolerance", "number", 0.01, "rad", "largest |q − q0| that needs no approach", 0.0, True),
        Key("approach", "bool", True, "", "move the arm to q0 first (false: refuse to start elsewhere)"),
        Key("handover_time", "number", 0.05, "s", "the blend from the approach's torque to the law's", 0.0),
        Key("shadow", "bool", False, "", "after the move to the start, send only a hold; the law's commands "
            "are recorded"),
        Key("force_source", "string", "robot", "", "the contact force: the robot's estimate, pinforce's "
            "from measured joint torques, or that with franky-sim's drive losses", choices=FORCE_SOURCES),
        LAW, *hold.KEYS,
        *supervisor.KEYS,
        *prefixed("approach", approach.KEYS),
        *prefixed("force", wrench.KEYS),
    )  # fmt: skip
    title: ClassVar[str] = "a Franka arm over libfranka"
    supervised: ClassVar[bool] = True

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext) -> FrankaPlant:
        return cls(params, context.robot)

    def __init__(self, params: Params, robot: Robot) -> None:
        if robot.n != JOINTS or robot.model.nq != JOINTS:
            raise PinforceError(
                f"a Franka arm has {JOINTS} joints; the scenario's robot has {robot.n}: set robot.urdf "
                "to the FR3's or the Panda's"
            )
        lower, upper = robot.position_limits
        limits = supervisor.Limits.from_params(params, lower, upper)
        self.params, self.robot, self.shadow = params, robot, bool(params["shadow"])
        self.data = robot.model.createData()  # the plant's own: the law's robot keeps its data
        self.supervisor = supervisor.Supervisor(limits)
        self.law_supervisor = supervisor.Supervisor(limits)  # the law's commands, in shadow mode
        K, D = (np.array(params[k], dtype=float) for k in ("hold_stiffness", "hold_damping"))
        self.hold = hold.Hold(K, D, limits.torque, limits.torque_rate * CYCLE)
        self.approach = approach.Approach.for_robot(unprefixed("approach", params, approach.KEYS), robot)
        self.observer = self.force_observer(params, robot)
        self.timing = CycleTimes(limits.deadline)
        self.trip: supervisor.Trip | None = None
        self.law_trip: supervisor.Trip | None = None  # the first limit the law would have broken (shadow)
        self.stopped: hold.Stopped | None = None
        self.approach_log: approach.ApproachLog | None = None  # the move to the start, if one was made
        self.mode_after: str | None = None
        self._franka: Any = None
        self._robot: Any = None  # pylibfranka.Robot
        self._control: Any = None  # its active torque control
        self._state: Any = None  # the last state read
        self._force = np.zeros(3)  # [N], the tool's force on the world at the last state
        self._read_at: float | None = None  # [s], perf_counter when it was read
        self._t0 = 0.0
        self._q_hold = np.zeros(JOINTS)
        self._handover = round(params["handover_time"] / CYCLE)  # N cycles
        self._tau_h = np.zeros(JOINTS)  # τ_h [N·m]
        self._k = 0  # the scenario's cycles so far

    @staticmethod
    def force_observer(params: Params, robot: Robot) -> wrench.MomentumObserver | None:
        """The observer of the contact force from τ_J, or None where the robot's estimate is read."""
        source = params["force_source"]
        if source == "robot":
            return None
        keys = dict(unprefixed("force", params, wrench.KEYS))
        if source == "franky_sim":
            from pinforce.plants.franka.model import drive_losses, simulator_model

            losses = drive_losses(robot.model, simulator_model())
            keys.update({k: losses[k] for k in LOSSES if not keys[k]})
        return wrench.MomentumObserver(robot, Params(keys))

    def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
        """Check q0 (nq,) [rad], connect, check the robot, start torque control, approach q0 if it is
        not there; the first measurement of the scenario (t = 0)."""
        q0 = np.asarray(q0, dtype=float)
        self.approach.check_target(q0)  # the start posture inside the limits, before any connection
        limits = self.supervisor.limits
        checks.inside_workspace(self._tool(q0), limits, "the scenario's start posture q0 puts", PinforceError)
        self._franka = pylibfranka()
        host = self.params["host"]
        self._robot = connect(host, self.params["realtime"])
        q = np.array(self._robot.read_once().q)
        checks.the_scenarios_robot(self.robot, q, host)
        checks.inside_workspace(self._tool(q), limits, f"the arm at {host} has", RobotError)
        far = float(np.abs(q - q0).max()) > self.params["start_tolerance"]
        if far and not self.params["approach"]:
            i = int(np.argmax(np.abs(q - q0)))
            raise RobotError(
                f"the arm at {host} is {abs(q[i] - q0[i]):.3g} rad from the scenario's start at joint "
                f"{i + 1} and plant.approach is false; bring it to q0 = {np.round(q0, 4).tolist()} first"
            )
        if far:
            self.approach.plan(q, q0, CYCLE)  # a move ruckig cannot make is refused before any torque
        self._q_hold = q
        self._control = self._robot.start_torque_control()
        state, _ = self._control.readOnce()
        if self.observer is not None:
            self.observer.start(np.array(state.q), np.array(state.dq))
        self._read(state, 0.0)
        if far:
            self._approach(q0)
        self._t0 = self._state.time.to_sec()
        self._q_hold = np.array(self._state.q)
        self._tau_h = self.supervisor.last_sent.copy()
        return self._measurement(0.0)

    def _approach(self, q0: np.ndarray) -> None:
        """The move to q0 and its settling (:mod:`.approach`), one cycle at a time through the
        supervisor, from the state read; a trip stops the run as in :meth:`step`."""
        q, v = np.array(self._state.q), np.array(self._state.dq)
        plan = self.approach.plan(q, q0, CYCLE, v)
        self.approach_log = log = approach.ApproachLog(plan)  # kept, as far as it got, on a trip too
        t_start = self._state.time.to_sec()
        for k in range(len(plan.t)):
            q, v = np.array(self._state.q), np.array(self._state.dq)
            q_ref, v_ref = plan.row(k)
            G = self._gravity(q)
            total = self.approach.torque(G, q, v, q_ref, v_ref)
            log.add(self._state.time.to_sec() - t_start, q, v, k, total)
            self._send(total - G, total, q, v, 0.0)

    def step(self, U: np.ndarray, period: float) -> Measurement:
        """Check and send the cycle's torque for U (n,) [N·m]; the next state. ``period`` must be 1 ms."""
        compute = time.perf_counter() - (self._read_at or 0.0)
        self.timing.computed(compute)
        if abs(period - CYCLE) > 1e-12:
            raise PinforceError("a Franka's control period is 1 ms; set simulation.control_period = 1e-3 s")
        U = np.asarray(U, dtype=float)
        if U.shape != (JOINTS,):
            raise PinforceError(f"the law's command has shape {U.shape}; a Franka takes ({JOINTS},) torques")
        q, v = np.array(self._state.q), np.array(self._state.dq)
        G = self._gravity(q)
        if self.shadow:
            tool = self._tool(q)
            would = self.law_supervisor.check(q, v, tool, self._force, U, U - G, CYCLE, 0.0)
            self.law_trip = self.law_trip or would
            if would is not None and would.limit == "non_finite":  # nothing left to record: stop
                self._stop(would)
            sent = self.hold.torque(q, v, self._q_hold, self.supervisor.last_sent)
            self._send(sent, sent + G, q, v, compute)
        else:
            sent = U - G
            if self._k < self._handover:
                sent = self._tau_h + (self._k + 1) / self._handover * (sent - self._tau_h)
            self._send(sent, sent + G, q, v, compute)
        self._k += 1
        return self._measurement(self._state.time.to_sec() - self._t0)

    def _gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q) (n,) [N·m] of pinforce's model, in the plant's own data."""
        return np.array(pin.computeGeneralizedGravity(self.robot.model, self.data, q))

    def _tool(self, q: np.ndarray) -> np.ndarray:
        """The tool's position (3,) [m], world frame, in the plant's own data."""
        pin.forwardKinematics(self.robot.model, self.data, q)
        return np.array(
            pin.updateFramePlacement(self.robot.model, self.data, self.robot.frame_id).translation
        )

    def _send(
        self, sent: np.ndarray, total: np.ndarray, q: np.ndarray, v: np.ndarray, compute: float
    ) -> None:
        """Check τ = ``sent`` (n,) [N·m] (``total`` = τ + G) with the state it answers, write it, read the
        next state; a trip or the robot's own stop ends the run (:class:`SupervisorStop`)."""
        trip = self.supervisor.check(q, v, self._tool(q), self._force, total, sent, CYCLE, compute)
        if trip is not None:
            self._stop(trip)
        with signals.deferred():  # a signal waits for the read: the stop then begins from a fresh state
            try:
                self._control.writeOnce(self._franka.Torques(sent.tolist()))
                state, _ = self._control.readOnce()
            except (self._franka.ControlException, self._franka.NetworkException) as exc:
                self._control = None  # libfranka ended the motion itself
                self.close()
                raise SupervisorStop(f"the robot stopped the motion: {' '.join(str(exc).split())}") from None
            self._read(state, CYCLE)

    def _stop(self, trip: supervisor.Trip) -> None:
        """The orderly stop for ``trip``, then :class:`SupervisorStop`."""
        self.trip = trip
        self.close()
        raise SupervisorStop(f"stopped by the safety supervisor ({trip.limit}): {trip.message}")

    def _read(self, state: Any, period: float) -> None:
        """Keep ``state`` for the next step, its timing, and the contact force F (3,) [N] at it:
        the tool's on the world, from the robot's estimate or from τ_J over the ``period`` [s] before."""
        now = time.perf_counter()
        step = state.time.to_sec() - self._state.time.to_sec() if self._state is not None else 0.0
        self.timing.read(now, self._read_at, step, float(state.control_command_success_rate))
        if self.observer is None:
            self._force = -np.array(state.O_F_ext_hat_K[:3])
        else:
            q, v = np.array(state.q), np.array(state.dq)
            if self._state is not None:
                self.observer.update(q, v, np.array(state.tau_J), period)
            self._force = self.observer.contact(q, self.observer.r).force
        self._state, self._read_at = state, now

    def _measurement(self, t: float) -> Measurement:
        """The last state read as a measurement at t [s] of the scenario; F in task coordinates (p,)."""
        state = self._state
        return Measurement(t, np.array(state.q), np.array(state.dq), self._force[self.robot.axes].copy())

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

    def write(self, out: Path) -> None:
        """The move to the start, if one was made, as ``approach.npz`` in the run folder ``out``."""
        if self.approach_log is not None:
            self.approach_log.save(out)

    @property
    def integrator(self) -> str:
        """What steps the arm: the robot itself, over libfranka."""
        return "libfranka"

    def describe(self) -> dict[str, Any]:
        """The plant's keys of summary.json: host, shadow, the force's source, timing, the move to the
        start, the trip, the orderly stop, the robot's mode after."""
        trip = self.trip or None
        source = {
            "robot": "the robot's external-wrench estimate (O_F_ext_hat_K)",
            "joint_torques": "pinforce's momentum observer on the measured joint torques tau_J",
            "franky_sim": "pinforce's momentum observer on tau_J, franky-sim's drive losses",
        }[self.params["force_source"]]
        return {
            "robot_host": self.params["host"],
            "shadow": self.shadow,
            "robot_time_at_start_s": self._t0,  # the robot's clock at t = 0 of the scenario
            "contact_force_source": source,
            "timing": self.timing.summary(),
            "approach": self.approach_log.summary() if self.approach_log is not None else None,
            "supervisor_trip": trip._asdict() if trip else None,
            "shadow_law_trip": self.law_trip._asdict() if self.law_trip else None,
            "orderly_stop": self.stopped._asdict() if self.stopped else None,
            "robot_mode_after": self.mode_after,
        }
