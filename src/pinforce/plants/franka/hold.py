"""The hold command and the orderly stop: how a robot run ends, whatever ends it.

The hold is a joint impedance about a posture q_h, its change per cycle bounded by the torque rate,
so that the torque sent never jumps (a jump past libfranka's 1000 N·m/s is a reflex of the robot):

    τ*_k = clip(K (q_h − q_k) − D q̇_k, −τ_max, τ_max)
    τ_k  = τ_k−1 + clip(τ*_k − τ_k−1, −τ̇_max h, τ̇_max h)                          (n,) [N·m]

(the robot adds gravity itself). K, D default to libfranka's examples' joint impedance gains.

The orderly stop sends the hold about the posture where it began, one cycle at a time, until the arm
is still (every |q̇_i| below ``still_speed`` with τ_k = τ*_k) or ``cycles`` have passed; its last
command finishes the motion, after which the robot holds its posture itself, idle.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from pinforce.schema import Key

HOLD_STIFFNESS = [600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0]  # [N·m/rad], libfranka's examples
HOLD_DAMPING = [50.0, 50.0, 50.0, 50.0, 30.0, 25.0, 15.0]  # [N·m·s/rad]

KEYS = (
    Key("hold_stiffness", "vector", HOLD_STIFFNESS, "N·m/rad", "the hold's joint stiffness K", 0.0),
    Key("hold_damping", "vector", HOLD_DAMPING, "N·m·s/rad", "the hold's joint damping D", 0.0),
    Key("stop_cycles", "integer", 1000, "", "most cycles of the orderly stop before it finishes", 1),
    Key("still_speed", "number", 0.02, "rad/s", "the speed below which the arm counts as still", 0.0, True),
)


class Hold(NamedTuple):
    """The hold's gains K, D (n,), its torque bound τ_max (n,) [N·m] and its largest change per cycle
    τ̇_max h [N·m]."""

    K: np.ndarray
    D: np.ndarray
    limit: np.ndarray
    step: float

    def torque(self, q: np.ndarray, v: np.ndarray, q_hold: np.ndarray, last: np.ndarray) -> np.ndarray:
        """τ_k from q, q̇, q_h and τ_k−1 (n,): the formula of the module."""
        target = np.clip(self.K * (q_hold - q) - self.D * v, -self.limit, self.limit)
        return np.asarray(last + np.clip(target - last, -self.step, self.step))

    def settled(
        self, v: np.ndarray, q: np.ndarray, q_hold: np.ndarray, sent: np.ndarray, still: float
    ) -> bool:
        """Whether the arm is still and the hold is no longer rate-bound (τ_k = τ*_k)."""
        target = np.clip(self.K * (q_hold - q) - self.D * v, -self.limit, self.limit)
        return bool(np.all(np.abs(v) < still) and np.all(np.abs(target - sent) <= self.step))


class Stopped(NamedTuple):
    """How the orderly stop went: its cycles, whether the arm was still when it finished the motion."""

    cycles: int
    still: bool


def stop(
    franka: Any, control: Any, state: Any, hold: Hold, last: np.ndarray, cycles: int, still: float
) -> Stopped:
    """The orderly stop from ``state`` (the last state read, not yet answered) and τ_−1 = ``last`` (n,):
    hold commands through ``control`` (libfranka's active torque control), the last one finishing the
    motion. ``franka``: the pylibfranka module."""
    q_hold = np.array(state.q)
    sent = np.array(last, dtype=float)
    for k in range(cycles):
        q, v = np.array(state.q), np.array(state.dq)
        sent = hold.torque(q, v, q_hold, sent)
        done = hold.settled(v, q, q_hold, sent, still) or k == cycles - 1
        command = franka.Torques(sent.tolist())
        command.motion_finished = done
        control.writeOnce(command)
        if done:
            return Stopped(k + 1, bool(np.all(np.abs(v) < still)))
        state, _ = control.readOnce()
    return Stopped(cycles, False)  # pragma: no cover (the loop returns on its last cycle)
