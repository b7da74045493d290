"""The orientation error of a tool on SO(3), and its rate, for pose tasks.

With R the tool's orientation and R_d the desired one (both world ← tool), the error
is the rotation that takes R to R_d, expressed in the world-aligned frame:

    E = R_d Rᵀ,    e_R = log(E) ∈ R³ [rad],    |e_R| the angle between the two.

With ω and ω_d the angular velocities in the world frame (Ṙ = [ω]× R), E moves as
Ė = [ω_E]× E with ω_E = ω_d − E ω, so

    ė_R = J_l⁻¹(e_R) (ω_d − E ω),

J_l⁻¹ the inverse left Jacobian of SO(3) (Pinocchio's ``Jlog3(E) Eᵀ``). At small
errors E ≈ I and ė_R ≈ ω_d − ω: the rows of the LOCAL_WORLD_ALIGNED frame Jacobian
that give ω = J_ω q̇ then make e_R behave like a position error.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def orientation_error(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """e_R = log(R_d Rᵀ) (3,) [rad], world-aligned."""
    return np.asarray(pin.log3(R_d @ R.T))


def orientation_error_rate(
    R_d: np.ndarray, R: np.ndarray, omega_d: np.ndarray, omega: np.ndarray
) -> np.ndarray:
    """ė_R = J_l⁻¹(e_R) (ω_d − E ω) (3,) [rad/s], with E = R_d Rᵀ and ω, ω_d world-frame [rad/s]."""
    E = R_d @ R.T
    return np.asarray(pin.Jlog3(E) @ E.T @ (omega_d - E @ omega))


def orientation_error_jacobian(R_d: np.ndarray, R: np.ndarray, J_omega: np.ndarray) -> np.ndarray:
    """∂e_R/∂q = −Jlog3(E) J_ω (3, n) for a fixed R_d, with J_ω (3, n) the angular rows of the
    LOCAL_WORLD_ALIGNED frame Jacobian (ω = J_ω q̇): the rate above with ω_d = 0, Eᵀ E = I."""
    return np.asarray(-pin.Jlog3(R_d @ R.T) @ J_omega)


def desired_frames(errors: np.ndarray, tools: np.ndarray, Xd: np.ndarray) -> np.ndarray:
    """The desired frames (k, 4, 4), world ← (Xd, R_d), of k samples of a pose task, from their
    orientation errors e_R = log(R_d Rᵀ) (k, 3), the tool's frames (k, 4, 4) (R their rotations) and
    Xd (k, 3) [m]: R_d = exp(e_R) R, :func:`orientation_error` undone."""
    frames = np.tile(np.eye(4), (len(Xd), 1, 1))
    rotations = [pin.exp3(e) @ tool[:3, :3] for e, tool in zip(errors, tools, strict=True)]
    frames[:, :3, :3] = np.reshape(rotations, (-1, 3, 3))
    frames[:, :3, 3] = Xd
    return frames


def angle(R_d: np.ndarray, R: np.ndarray) -> float:
    """The angle of R_d Rᵀ [rad], in [0, π]: |e_R|."""
    cos = (np.trace(R_d @ R.T) - 1.0) / 2.0
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


def tool_down(tilt_deg: float = 0.0, axis: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> np.ndarray:
    """A tool orientation whose z axis points down the world's −z, tilted by ``tilt_deg`` about the
    horizontal world ``axis``: R = exp(tilt [a]×) R_x(π) (3, 3)."""
    a = np.asarray(axis, dtype=float)
    if abs(a[2]) > 1e-12 or not np.linalg.norm(a) > 0.0:
        raise ValueError(f"the tilt axis must be horizontal and nonzero, got {list(axis)}")
    down = np.diag([1.0, -1.0, -1.0])  # a half turn about world x
    return np.asarray(pin.exp3(np.radians(tilt_deg) * a / np.linalg.norm(a))) @ down
