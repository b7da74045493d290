"""Desired tool orientations along a motion: held constant, or turned from one to another (slerp).

The turn from R₀ to R₁ follows the same time law s(t) ∈ [0, 1] as the position:

    R_d(t) = R₀ exp(s(t) θ [a]×),   θ a = log(R₀ᵀ R₁)   (the shortest turn, body axis a),
    ω_d = s˙ θ R₀ a,   ω̇_d = s̈ θ R₀ a   (world frame; exp(φ[a]×) a = a keeps the axis fixed).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from pinforce.world.trajectories.base import Law, paper_time_law

TimeLaw = Law  # (t, duration, sweep) -> (s, ṡ, s̈), on floats or arrays


class OrientationSample(NamedTuple):
    """The desired orientation at one instant."""

    R_d: np.ndarray  # (3, 3), world ← tool
    omega_d: np.ndarray  # (3,) [rad/s], world frame
    omega_d_dot: np.ndarray  # (3,) [rad/s²], world frame


class Slerp:
    """R_d(t) from R₀ to R₁ in ``duration`` [s] along ``time_law``; R₁ = R₀ holds R₀ still."""

    def __init__(
        self,
        R0: np.ndarray,
        R1: np.ndarray | None = None,
        duration: float = 1.0,
        time_law: TimeLaw = paper_time_law,
    ) -> None:
        self.R0 = np.array(R0, dtype=float)
        R1 = self.R0 if R1 is None else np.asarray(R1, dtype=float)
        for name, R in (("R0", self.R0), ("R1", R1)):
            if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
                raise ValueError(f"{name} must be a rotation matrix (orthonormal, det +1)")
        self._turn = np.asarray(pin.log3(self.R0.T @ R1))  # θ a, body frame of R₀
        self._world_axis = self.R0 @ self._turn  # θ R₀ a
        self.duration = float(duration)
        self.time_law = time_law

    def sample_many(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """R_d (N, 3, 3), ω_d (N, 3), ω̇_d (N, 3) at the times t (N,) [s]: the turn about one fixed
        axis by Rodrigues' formula, exp(φ[a]×) = I + sin φ [a]× + (1 − cos φ) [a]×², in arrays."""
        s, s_dot, s_ddot = (np.broadcast_to(x, np.shape(t)) for x in self.time_law(t, self.duration, 1.0))
        theta = float(np.linalg.norm(self._turn))
        if theta == 0.0:
            zeros = np.zeros((len(t), 3))
            return np.broadcast_to(self.R0, (len(t), 3, 3)).copy(), zeros, zeros.copy()
        A = pin.skew(self._turn / theta)
        phi = (s * theta)[:, None, None]
        turn = np.eye(3) + np.sin(phi) * A + (1.0 - np.cos(phi)) * (A @ A)
        return self.R0 @ turn, s_dot[:, None] * self._world_axis, s_ddot[:, None] * self._world_axis

    def sample(self, t: float) -> OrientationSample:
        s, s_dot, s_ddot = self.time_law(t, self.duration, 1.0)
        R_d = self.R0 @ pin.exp3(s * self._turn)
        return OrientationSample(R_d, s_dot * self._world_axis, s_ddot * self._world_axis)
