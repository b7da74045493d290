"""The safety supervisor of a robot run: every command is checked, with the state it answers, before it
is written; the first limit it breaks stops the run (a :class:`Trip`).

Per cycle k, with the measured state (q_k, q̇_k), the tool's position p_k (3,) [m] (world frame), the
contact force f_k (3,) [N] where one is known, the law's command U_k (n,) [N·m], the torque sent
τ_k = U_k − G(q_k) (n,) [N·m] (the robot adds gravity itself), the control period h [s] and the law's
compute time c_k [s], the limits are, in the order they are checked:

    non-finite:    U_k, τ_k, q_k, q̇_k all finite                       (a NaN or inf from any law)
    deadline:      c_k ≤ deadline, or fewer than ``deadline_misses`` cycles in a row beyond it
    torque:        |U_k,i| ≤ τ_max,i                                     (FR3: 87 N·m joints 1-4, 12 N·m 5-7)
    torque rate:   |τ_k,i − τ_k−1,i| / h ≤ τ̇_max                        (libfranka's 1000 N·m/s; τ_−1 = 0)
    joint limits:  q_low,i + margin ≤ q_k,i ≤ q_up,i − margin           (the URDF's limits)
    joint speed:   |q̇_k,i| ≤ q̇_max
    workspace:     p_min ≤ p_k ≤ p_max                                   (a box, world frame)
    contact force: |f_k| ≤ f_max

Every limit is a key of the ``[plant]`` table (:data:`KEYS`) with a safe default.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from pinforce.errors import ScenarioError
from pinforce.schema import Key, Params

FR3_TORQUE_LIMIT = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)  # [N·m], the FR3's and the Panda's

KEYS = (
    Key("torque_limit", "vector", list(FR3_TORQUE_LIMIT), "N·m", "largest |U| per joint", 0.0, True),
    Key("torque_rate_limit", "number", 1000.0, "N·m/s", "largest rate of the torque sent", 0.0, True),
    Key("joint_limit_margin", "number", 0.05, "rad", "closest a joint may come to its URDF limits", 0.0),
    Key("joint_speed_limit", "number", 1.0, "rad/s", "largest joint speed", 0.0, True),
    Key("workspace_min", "vector", [-0.9, -0.9, 0.0], "m", "the tool's box, lower corner (world)", length=3),
    Key("workspace_max", "vector", [0.9, 0.9, 1.3], "m", "the tool's box, upper corner (world)", length=3),
    Key("contact_force_limit", "number", 30.0, "N", "largest contact force |f|", 0.0, True),
    Key("deadline", "number", 5e-4, "s", "the law's compute time per cycle allowed", 0.0, True),
    Key("deadline_misses", "integer", 3, "", "cycles in a row beyond the deadline that stop the run", 1),
)


class Trip(NamedTuple):
    """A broken limit: ``limit`` names it (a key of :data:`KEYS`, or ``non_finite``), ``message`` says how."""

    limit: str
    message: str


@dataclass(frozen=True)
class Limits:
    """The supervisor's limits. Shapes: torque, joint_low, joint_high (n,); workspace_min, _max (3,)."""

    torque: np.ndarray  # [N·m]
    torque_rate: float  # [N·m/s]
    joint_low: np.ndarray  # [rad], the URDF's lower limits + margin
    joint_high: np.ndarray  # [rad], the URDF's upper limits − margin
    joint_speed: float  # [rad/s]
    workspace_min: np.ndarray  # [m]
    workspace_max: np.ndarray  # [m]
    contact_force: float  # [N]
    deadline: float  # [s]
    deadline_misses: int

    @classmethod
    def from_params(cls, params: Params, lower: np.ndarray, upper: np.ndarray) -> Limits:
        """From the checked ``[plant]`` table and the URDF's joint limits (n,) [rad]."""
        n = len(lower)
        torque = np.array(params["torque_limit"], dtype=float)
        if torque.shape != (n,):
            raise ScenarioError(f"plant.torque_limit needs {n} numbers, one per joint, got {len(torque)}")
        low, high = np.asarray(params["workspace_min"]), np.asarray(params["workspace_max"])
        if not np.all(low < high):
            raise ScenarioError(
                f"plant.workspace_min {low.tolist()} must be below plant.workspace_max {high.tolist()} "
                "on each axis"
            )
        margin = params["joint_limit_margin"]
        if not np.all(lower + margin < upper - margin):
            raise ScenarioError(f"plant.joint_limit_margin {margin:g} rad closes a joint's range of the URDF")
        return cls(
            torque, params["torque_rate_limit"], lower + margin, upper - margin, params["joint_speed_limit"],
            low, high, params["contact_force_limit"], params["deadline"], params["deadline_misses"],
        )  # fmt: skip


class Supervisor:
    """Checks each cycle against :class:`Limits`; keeps the last torque sent and the deadline's misses."""

    def __init__(self, limits: Limits) -> None:
        self.limits = limits
        self.last_sent = np.zeros(len(limits.torque))  # τ_−1 = 0: before the run, only gravity is commanded
        self.in_a_row = 0  # deadline misses in a row
        self.misses = 0  # deadline misses in all
        n, lim = len(limits.torque), limits
        # the bounds of every per-joint and per-axis check at once, in the order of _values
        self._bounds = np.concatenate((
            lim.torque, np.full(n, lim.torque_rate), lim.joint_high, -lim.joint_low,
            np.full(n, lim.joint_speed), lim.workspace_max, -lim.workspace_min,
        ))  # fmt: skip

    def check(
        self,
        q: np.ndarray,
        v: np.ndarray,
        tool: np.ndarray,
        force: np.ndarray | None,
        U: np.ndarray,
        sent: np.ndarray,
        period: float,
        compute: float,
    ) -> Trip | None:
        """The first limit cycle k breaks, or None; q, q̇, U, τ sent (n,), tool (3,) [m], force (3,) [N]
        or None, period h and compute time c [s]. A cycle that passes becomes τ_k−1 of the next.

        Every bound is first compared in one pass (a NaN fails it too); only a cycle that fails it is
        checked limit by limit, in the module's order, to name the first it breaks."""
        lim = self.limits
        values = np.concatenate((
            np.abs(U), np.abs(sent - self.last_sent) / period, q, -q, np.abs(v), tool, -tool,
        ))  # fmt: skip
        within = bool(np.all(values <= self._bounds)) and compute <= lim.deadline
        if within and (force is None or float(np.linalg.norm(force)) <= lim.contact_force):
            self.in_a_row = 0
            self.last_sent = np.array(sent, dtype=float)
            return None
        return self._first_broken(q, v, tool, force, U, sent, period, compute)

    def _first_broken(
        self,
        q: np.ndarray,
        v: np.ndarray,
        tool: np.ndarray,
        force: np.ndarray | None,
        U: np.ndarray,
        sent: np.ndarray,
        period: float,
        compute: float,
    ) -> Trip | None:
        """:meth:`check` limit by limit; None if only the deadline was missed, fewer times in a row than
        allowed."""
        lim = self.limits
        if not all(np.all(np.isfinite(a)) for a in (U, sent, q, v)):
            what = "the law's command" if not np.all(np.isfinite(U)) else "the state or the torque sent"
            return Trip("non_finite", f"{what} is not finite (U = {_show(U)} N·m)")
        if compute > lim.deadline:
            self.in_a_row += 1
            self.misses += 1
            if self.in_a_row >= lim.deadline_misses:
                return Trip(
                    "deadline",
                    f"the law took {1e3 * compute:.3g} ms, beyond the deadline {1e3 * lim.deadline:.3g} ms, "
                    f"{self.in_a_row} cycles in a row",
                )
        else:
            self.in_a_row = 0
        checks = (
            ("torque_limit", "torque", np.abs(U), lim.torque, "N·m", "beyond"),
            ("torque_rate_limit", "torque rate", np.abs(sent - self.last_sent) / period, lim.torque_rate,
             "N·m/s", "beyond"),
            ("joint_limit_margin", "position", lim.joint_low - q, 0.0, "rad", "below"),
            ("joint_limit_margin", "position", q - lim.joint_high, 0.0, "rad", "above"),
            ("joint_speed_limit", "speed", np.abs(v), lim.joint_speed, "rad/s", "beyond"),
        )  # fmt: skip
        for check in checks:
            if (trip := _beyond(*check)) is not None:
                return trip
        outside = (tool < lim.workspace_min) | (tool > lim.workspace_max)
        if np.any(outside):
            axis = "xyz"[int(np.argmax(outside))]
            return Trip(
                "workspace",
                f"the tool at {_show(tool)} m left the workspace box {_show(lim.workspace_min)} to "
                f"{_show(lim.workspace_max)} m along {axis}",
            )
        if force is not None and (magnitude := float(np.linalg.norm(force))) > lim.contact_force:
            return Trip(
                "contact_force_limit",
                f"the contact force {magnitude:.3g} N is beyond the limit {lim.contact_force:g} N",
            )
        self.last_sent = np.array(sent, dtype=float)
        return None


def _beyond(
    key: str, what: str, value: np.ndarray, limit: np.ndarray | float, unit: str, how: str = "beyond"
) -> Trip | None:
    """A :class:`Trip` naming the first joint (1-based) whose ``value`` exceeds ``limit``, or None.
    For the joint limits, ``value`` is the distance past the margin (positive: inside the margin)."""
    excess = value - limit
    if not np.any(excess > 0.0):
        return None
    i = int(np.argmax(excess > 0.0))
    if how == "beyond":
        bound = limit[i] if isinstance(limit, np.ndarray) else limit
        return Trip(
            key, f"joint {i + 1}'s {what} {value[i]:.4g} {unit} is beyond the limit {bound:.4g} {unit}"
        )
    return Trip(
        key, f"joint {i + 1} is {value[i]:.3g} {unit} {how} what its URDF limits and the margin leave"
    )


def _show(a: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.3g}" for x in np.asarray(a, dtype=float)) + "]"
