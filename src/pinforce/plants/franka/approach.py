"""Getting there: phase 1 of a robot run, from wherever the arm is to the scenario's start posture.

A real arm starts where it was left. Before the scenario's law takes over, a joint-space
move brings it to the start posture q₀ (the inverse kinematics of Xd(0)), then holds it
there while it settles:

1. **Move.** A time-optimal, jerk-limited profile per joint from (q_a, q̇_a, q̈ = 0) to
   (q₀, 0, 0), time-synchronised (every joint arrives together), by ruckig's offline
   trajectory (``Ruckig``, ``InputParameter``, ``Trajectory``), with

       |q̇ᵢ| ≤ v̄ᵢ = min(max_speed, URDF velocity limitᵢ),   |q̈ᵢ| ≤ ā,   |q⃛ᵢ| ≤ j̄,

   and every joint inside its URDF limits (checked on the profile's extrema; a move from
   rest between two postures inside the limits never leaves their box). A single joint
   that reaches both v̄ and ā over a distance D takes T = D/v̄ + v̄/ā + ā/j̄ [s].
2. **Settle.** The reference holds q₀ (q̇ = q̈ = 0) for ``settle_time`` [s].

The reference is sampled once per control period: :class:`JointReference` rows k = 0..N−1
at t_k = k·period. The law that follows it is joint PD plus the model's gravity,

    τ = G(q) + Kp (q_ref − q) + Kd (q̇_ref − q̇)      [N·m], Kp, Kd (n, n)

(:meth:`Approach.torque`), so that a plant that adds gravity itself (libfranka) sends
τ − G(q), as for the scenario's law.

The run folder records the phase: :class:`ApproachLog` keeps each cycle's measured (q, q̇),
reference and torque, and writes them as ``approach.npz`` beside the scenario's
``trajectory.npz`` (t from the phase's start; the scenario's t = 0 is the phase's end), with
its figures (:meth:`ApproachLog.summary`) for ``summary.json``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from pinforce.errors import PinforceError
from pinforce.files import atomic
from pinforce.matrices import as_matrix, check_gain
from pinforce.schema import Key, Params

if TYPE_CHECKING:
    from pinforce.robot.model import Robot

# libfranka's joint impedance example: stiff shoulders, a soft wrist
FR3_KP = [600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0]  # [N·m/rad]
FR3_KD = [50.0, 50.0, 50.0, 50.0, 30.0, 25.0, 15.0]  # [N·m·s/rad]

KEYS = (
    Key(
        "max_speed",
        "number",
        0.5,
        "rad/s",
        "joint speed bound of the move, capped at each joint's URDF velocity limit",
        minimum=0.0,
        exclusive=True,
        maximum=10.0,
    ),
    Key(
        "max_acceleration",
        "number",
        1.0,
        "rad/s²",
        "joint acceleration bound",
        minimum=0.0,
        exclusive=True,
        maximum=100.0,
    ),
    Key("max_jerk", "number", 5.0, "rad/s³", "joint jerk bound", minimum=0.0, exclusive=True, maximum=1e4),
    Key(
        "settle_time",
        "number",
        0.5,
        "s",
        "hold at the start posture after the move",
        minimum=0.0,
        maximum=60.0,
    ),
    Key(
        "limit_margin",
        "number",
        0.01,
        "rad",
        "the start posture must lie this far inside the URDF joint limits",
        minimum=0.0,
        maximum=1.0,
    ),
    Key(
        "Kp",
        "gain",
        FR3_KP,
        "N·m/rad",
        "joint stiffness of the move's law",
        minimum=0.0,
        exclusive=True,
        maximum=1e5,
    ),
    Key(
        "Kd",
        "gain",
        FR3_KD,
        "N·m·s/rad",
        "joint damping of the move's law",
        minimum=0.0,
        exclusive=True,
        maximum=1e4,
    ),
)


class JointReference(NamedTuple):
    """The approach's reference, one row per control period: t (N,) [s] from the phase's start,
    q (N, n) [rad], v (N, n) [rad/s], a (N, n) [rad/s²]; ``move_steps`` rows move, the rest settle."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    move_duration: float  # [s] ruckig's time-optimal duration of the move
    move_steps: int

    @property
    def duration(self) -> float:
        """The whole phase, move and settle [s]."""
        return float(self.t[-1])

    def row(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(q_ref, q̇_ref) at control period k; the last row (the target, at rest) past the end."""
        k = min(k, len(self.t) - 1)
        return self.q[k], self.v[k]


class Approach:
    """The move to the start and the law that follows it; ``params`` holds :data:`KEYS`.

    Args:
        lower, upper: joint position limits (n,) [rad] (the URDF's).
        velocity_limit: the URDF's joint velocity limits (n,) [rad/s].
    """

    def __init__(
        self, params: Params, lower: np.ndarray, upper: np.ndarray, velocity_limit: np.ndarray
    ) -> None:
        n = len(lower)
        self.params = params
        self.lower, self.upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
        self.max_speed = np.minimum(float(params.max_speed), np.asarray(velocity_limit, dtype=float))
        if not np.all(self.max_speed > 0.0):
            raise PinforceError(f"the URDF gives a joint velocity limit of 0; limits: {list(velocity_limit)}")
        self.Kp = as_matrix("approach.Kp", params.Kp, n)
        self.Kd = as_matrix("approach.Kd", params.Kd, n)
        check_gain("approach.Kp", self.Kp, n, definite=True)
        check_gain("approach.Kd", self.Kd, n, definite=True)

    @classmethod
    def for_robot(cls, params: Params, robot: Robot) -> Approach:
        """The approach within the robot model's URDF limits."""
        lower, upper = robot.position_limits
        return cls(params, lower, upper, np.array(robot.model.velocityLimit, dtype=float))

    def check_target(self, q_target: np.ndarray) -> None:
        """A one-line :class:`PinforceError` unless q_target is ``limit_margin`` inside the limits."""
        margin = float(self.params.limit_margin)
        outside = np.flatnonzero((q_target < self.lower + margin) | (q_target > self.upper - margin))
        if outside.size:
            i = int(outside[0])
            raise PinforceError(
                f"the start posture's joint {i + 1} is {q_target[i]:.4f} rad, not {margin:g} rad inside its "
                f"limits [{self.lower[i]:.4f}, {self.upper[i]:.4f}]; change robot.start_posture"
            )

    def plan(
        self, q_now: np.ndarray, q_target: np.ndarray, period: float, v_now: np.ndarray | None = None
    ) -> JointReference:
        """The reference from (q_now, v_now) to q_target at rest, sampled every ``period`` [s].

        Raises :class:`PinforceError` if the target is not inside the limits, the arm is outside
        them, or the profile would leave them (possible only when it starts moving)."""
        from ruckig import InputParameter, Result, Ruckig, Trajectory

        q_now, q_target = np.asarray(q_now, dtype=float), np.asarray(q_target, dtype=float)
        n = len(q_target)
        v_now = np.zeros(n) if v_now is None else np.asarray(v_now, dtype=float)
        self.check_target(q_target)
        outside = np.flatnonzero((q_now < self.lower) | (q_now > self.upper))
        if outside.size:
            i = int(outside[0])
            raise PinforceError(
                f"the arm's joint {i + 1} is at {q_now[i]:.4f} rad, outside its limits "
                f"[{self.lower[i]:.4f}, {self.upper[i]:.4f}]; move it inside by hand first"
            )
        inp = InputParameter(n)
        inp.current_position, inp.current_velocity = q_now.tolist(), v_now.tolist()
        inp.current_acceleration = [0.0] * n
        inp.target_position, inp.target_velocity, inp.target_acceleration = (
            q_target.tolist(),
            [0.0] * n,
            [0.0] * n,
        )
        inp.max_velocity = self.max_speed.tolist()
        inp.max_acceleration = [float(self.params.max_acceleration)] * n
        inp.max_jerk = [float(self.params.max_jerk)] * n
        trajectory = Trajectory(n)
        result = Ruckig(n).calculate(inp, trajectory)
        if result not in (Result.Working, Result.Finished):
            raise PinforceError(
                f"ruckig found no move to the start posture ({result}); check the approach's limits"
            )
        extrema = trajectory.position_extrema
        low, high = np.array([b.min for b in extrema]), np.array([b.max for b in extrema])
        if np.any(low < self.lower) or np.any(high > self.upper):
            raise PinforceError(
                "the move to the start posture would leave the joint limits; start the arm at rest"
            )
        move = float(trajectory.duration)
        move_steps = int(np.ceil(move / period - 1e-9)) + 1
        steps = move_steps + round(float(self.params.settle_time) / period)
        t = np.arange(steps) * period
        q, v, a = np.empty((steps, n)), np.zeros((steps, n)), np.zeros((steps, n))
        for k in range(move_steps):
            q[k], v[k], a[k] = trajectory.at_time(min(t[k], move))
        q[move_steps - 1], v[move_steps - 1], a[move_steps - 1] = q_target, 0.0, 0.0
        q[move_steps:] = q_target
        return JointReference(t, q, v, a, move, move_steps)

    def torque(
        self, G: np.ndarray, q: np.ndarray, v: np.ndarray, q_ref: np.ndarray, v_ref: np.ndarray
    ) -> np.ndarray:
        """τ = G(q) + Kp (q_ref − q) + Kd (q̇_ref − q̇) (n,) [N·m], G the model's gravity at q."""
        return G + self.Kp @ (q_ref - q) + self.Kd @ (v_ref - v)

    def settled(
        self, q: np.ndarray, v: np.ndarray, q_target: np.ndarray, position: float, speed: float
    ) -> bool:
        """Within ``position`` [rad] of q_target on every joint, each slower than ``speed`` [rad/s]."""
        return bool(np.all(np.abs(q - q_target) <= position) and np.all(np.abs(v) <= speed))


APPROACH_FILE = "approach.npz"


class ApproachLog:
    """The approach as it ran, one row per cycle: t (K,) [s] from the phase's start, q, v (K, n)
    measured [rad], [rad/s], q_ref, v_ref (K, n) the reference, tau (K, n) [N·m] the torque of
    :meth:`Approach.torque` (gravity included)."""

    NAMES = ("q", "v", "q_ref", "v_ref", "tau")

    def __init__(self, reference: JointReference) -> None:
        self.reference = reference
        self.t: list[float] = []
        self.columns: dict[str, list[np.ndarray]] = {name: [] for name in self.NAMES}

    def add(self, t: float, q: np.ndarray, v: np.ndarray, k: int, tau: np.ndarray) -> None:
        """Cycle k's measurement (q, q̇) at t [s], its reference row k and the torque τ sent for it."""
        q_ref, v_ref = self.reference.row(k)
        self.t.append(float(t))
        for name, value in zip(self.NAMES, (q, v, q_ref, v_ref, tau), strict=True):
            self.columns[name].append(np.array(value, dtype=float))

    def arrays(self) -> dict[str, np.ndarray]:
        """t (K,) and q, v, q_ref, v_ref, tau (K, n)."""
        n = self.reference.q.shape[1]
        out = {"t": np.array(self.t, dtype=float)}
        out.update({name: np.array(rows).reshape(len(self.t), n) for name, rows in self.columns.items()})
        return out

    def summary(self) -> dict[str, Any]:
        """``move_duration_s`` (ruckig's), ``duration_s`` (as run), ``cycles``, ``max_tracking_error_rad``
        (largest |q − q_ref| over the phase) and ``final_error_rad`` (largest |q − q₀| at its end)."""
        a = self.arrays()
        if not len(a["t"]):
            return {"move_duration_s": self.reference.move_duration, "duration_s": 0.0, "cycles": 0}
        return {
            "move_duration_s": self.reference.move_duration,
            "duration_s": float(a["t"][-1] - a["t"][0]),
            "cycles": len(a["t"]),
            "max_tracking_error_rad": float(np.abs(a["q"] - a["q_ref"]).max()),
            "final_error_rad": float(np.abs(a["q"][-1] - self.reference.q[-1]).max()),
        }

    def save(self, out_dir: Path) -> Path:
        """Write :data:`APPROACH_FILE` into out_dir atomically; its path."""
        path = Path(out_dir) / APPROACH_FILE
        arrays: dict[str, Any] = self.arrays()
        with atomic(path) as tmp:
            np.savez_compressed(tmp, **arrays)
        return path
