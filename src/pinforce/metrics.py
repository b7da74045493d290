"""The figures of merit of one run, for comparing controllers in a sweep.

All are computed from the recorded :class:`Result` (one sample per step):

- ``rms_error_m``, ``max_error_m``, ``final_error_m``: of |Xd − X| [m];
- ``force_target_n``: the force the run should press with [N]: the setpoint Fd
  for ``force-position``; for every other controller the force of the
  reference pressed ``depth`` into a wall (circular or plane) of the *nominal*
  stiffness, nᵀ Ke n × depth (what a designer who knows only Ke expects). NaN away from a wall;
- ``rms_force_error_n``, ``max_force_error_n``, ``final_force_error_n``: of |F| − target [N];
- ``peak_torque_nm``: max |Uᵢ| [N·m]; ``time_saturated``: share of samples
  where some |Uᵢ| is at its limit [0–1];
- ``joint_limit_excess_rad``: how far the joints went beyond the URDF's position
  limits (:func:`pinforce.limits.limit_excess`; 0 if they never did);
- ``chattering_nm_per_s``: total variation of U per second, Σₖ Σᵢ |Uᵢ(tₖ₊₁) − Uᵢ(tₖ)| / T [N·m/s];
- ``diverged``: the simulation blew up (non-finite state or a joint faster than
  ``max_joint_speed``) or the tracking error passed ``divergence_error_m``;
  ``divergence_time_s`` the first time it did (NaN otherwise).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pinforce.assembly import Setup
from pinforce.environments import PlaneWall
from pinforce.limits import limit_excess
from pinforce.result import DIVERGED, Result
from pinforce.uncertainty import saturated_fraction, torque_limits

METRICS = (
    "status",
    "diverged",
    "divergence_time_s",
    "rms_error_m",
    "max_error_m",
    "final_error_m",
    "force_target_n",
    "rms_force_n",
    "max_force_n",
    "rms_force_error_n",
    "max_force_error_n",
    "final_force_error_n",
    "peak_torque_nm",
    "time_saturated",
    "joint_limit_excess_rad",
    "chattering_nm_per_s",
    "condition_10_holds",
    "condition_10_margin",
    "duration_s",
)


def force_target(result: Result, setup: Setup) -> np.ndarray:
    """The force each sample should press with, (N,) [N]; NaN away from a wall (see the module)."""
    s = setup.scenario
    if s.environment.type not in ("wall", "plane"):
        return np.full(len(result.t), math.nan)
    if s.controller.type == "force-position":
        return np.full(len(result.t), s.controller.force_position.force_setpoint)
    env = setup.environment
    Ke = env.Ke
    if isinstance(env, PlaneWall):
        return np.full(len(result.t), float(env.normal @ Ke @ env.normal) * s.environment.plane.depth)
    d = result.Xd - np.asarray(s.trajectory.center)
    n = d / np.linalg.norm(d, axis=1, keepdims=True)
    return np.einsum("ki,ij,kj->k", n, Ke, n) * s.environment.wall.depth


def run_metrics(result: Result, setup: Setup, divergence_error_m: float = 0.2) -> dict[str, Any]:
    """The figures of merit of one run (see the module), in the order of :data:`METRICS`."""
    err = result.error
    force = result.force_magnitude
    target = force_target(result, setup)
    force_err = force - target
    T = float(result.t[-1] - result.t[0]) if len(result.t) > 1 else 0.0
    over = np.flatnonzero(err > divergence_error_m)
    diverged = result.status == DIVERGED or len(over) > 0
    if len(over):
        t_div = float(result.t[over[0]])
    elif result.status == DIVERGED:
        t_div = float(result.t[-1])
    else:
        t_div = math.nan
    tv = float(np.abs(np.diff(result.U, axis=0)).sum()) / T if T > 0 else math.nan
    has_force = not np.all(np.isnan(target))
    out: dict[str, Any] = {
        "status": result.status,
        "diverged": bool(diverged),
        "divergence_time_s": t_div,
        "rms_error_m": _rms(err),
        "max_error_m": float(err.max()),
        "final_error_m": float(err[-1]),
        "force_target_n": float(np.nanmean(target)) if has_force else math.nan,
        "rms_force_n": _rms(force),
        "max_force_n": float(force.max()),
        "rms_force_error_n": _rms(force_err) if has_force else math.nan,
        "max_force_error_n": float(np.abs(force_err).max()) if has_force else math.nan,
        "final_force_error_n": float(force_err[-1]) if has_force else math.nan,
        "peak_torque_nm": float(np.abs(result.U).max()),
        "time_saturated": saturated_fraction(result.U, torque_limits(setup.loop.controller)),
        "joint_limit_excess_rad": limit_excess(setup.robot, result).get("joint_limit_excess_rad", 0.0),
        "chattering_nm_per_s": tv,
        "condition_10_holds": bool(setup.condition.holds),
        "condition_10_margin": float(setup.condition.margin),
        "duration_s": T,
    }
    return out


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2)))
