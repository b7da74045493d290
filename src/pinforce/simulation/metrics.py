"""The figures of merit of one run, for comparing controllers in a sweep.

All are computed from the recorded :class:`Result` (one sample per step), beside
``controller_title``, the law that ran (with what wraps it):

- ``rms_error_m``, ``max_error_m``, ``final_error_m``: of |Xd − X| [m];
- ``rms_orientation_error_rad``, ``max_orientation_error_rad``: of the angle of R_d Rᵀ
  [rad] of a pose task (empty for a position task);
- ``force_target_n``: the force the run should press with [N]: the controller's
  own target if it regulates a force (force/position control), else the force the
  environment says a designer who knows only Ke expects (a wall: nᵀ Ke n × depth).
  NaN for an environment without a surface;
- ``rms_force_error_n``, ``max_force_error_n``, ``final_force_error_n``: of |F| − target [N];
- ``peak_torque_nm``: max |Uᵢ| [N·m]; ``time_saturated``: share of samples
  where some |Uᵢ| is at its limit [0–1];
- ``joint_limit_excess_rad``: how far the joints went beyond the URDF's position
  limits (:func:`pinforce.simulation.limits.limit_excess`; 0 if they never did);
- ``chattering_nm_per_s``: total variation of U per second, Σₖ Σᵢ |Uᵢ(tₖ₊₁) − Uᵢ(tₖ)| / T [N·m/s];
- ``condition_10_holds``, ``condition_10_margin``: condition (10) and the smallest
  eigenvalue of Kp − Ke − ΔKe [N/m] (its position block on a pose task), for laws that declare it
  (empty otherwise);
  ``preconditions_hold``: every precondition the law declares holds (empty if it declares none);
- ``diverged``: the simulation blew up (non-finite state or a joint faster than
  ``max_joint_speed``) or the tracking error passed ``divergence_error_m``;
  ``divergence_time_s`` the first time it did (NaN otherwise);
- ``monitor_warning_time_s``, ``monitor_zero_time_s``, ``estimate_converged_s``,
  ``estimate_final_error``, ``passivity_warning_time_s``,
  ``passivity_every_step_warning_time_s``, ``Kp_added_n_per_m``: the
  monitor's summary fields (:mod:`pinforce.monitoring.summary`),
  empty when its table is off.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from pinforce.control.uncertainty import saturated_fraction
from pinforce.simulation.limits import limit_excess
from pinforce.simulation.result import DIVERGED, Result

if TYPE_CHECKING:
    from pinforce.scenario.build import Setup

METRICS = (
    "controller_title",
    "status",
    "diverged",
    "divergence_time_s",
    "rms_error_m",
    "max_error_m",
    "final_error_m",
    "rms_orientation_error_rad",
    "max_orientation_error_rad",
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
    "preconditions_hold",
    "duration_s",
    "monitor_warning_time_s",
    "monitor_zero_time_s",
    "estimate_converged_s",
    "estimate_final_error",
    "passivity_warning_time_s",
    "passivity_every_step_warning_time_s",
    "Kp_added_n_per_m",
)


def force_target(result: Result, setup: Setup) -> np.ndarray:
    """The force each sample should press with, (N,) [N]; NaN without a surface (see the module)."""
    expected = setup.environment.expected_force(result.Xd)
    if expected is None:
        return np.full(len(result.t), math.nan)
    target = setup.loop.controller.force_target()
    return expected if target is None else np.full(len(result.t), target)


def run_metrics(result: Result, setup: Setup, divergence_error_m: float = 0.2) -> dict[str, Any]:
    """The figures of merit of one run (see the module), in the order of :data:`METRICS`."""
    err, angle = result.error, result.orientation_angle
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
    condition_10 = next((c for c in setup.preconditions if c.key == "condition_10"), None)
    out: dict[str, Any] = {
        "controller_title": setup.controller.label,
        "status": result.status,
        "diverged": bool(diverged),
        "divergence_time_s": t_div,
        "rms_error_m": _rms(err),
        "max_error_m": float(err.max()),
        "final_error_m": float(err[-1]),
        "rms_orientation_error_rad": None if angle is None else _rms(angle),
        "max_orientation_error_rad": None if angle is None else float(angle.max()),
        "force_target_n": float(np.nanmean(target)) if has_force else math.nan,
        "rms_force_n": _rms(force),
        "max_force_n": float(force.max()),
        "rms_force_error_n": _rms(force_err) if has_force else math.nan,
        "max_force_error_n": float(np.abs(force_err).max()) if has_force else math.nan,
        "final_force_error_n": float(force_err[-1]) if has_force else math.nan,
        "peak_torque_nm": float(np.abs(result.U).max()),
        "time_saturated": saturated_fraction(result.U, setup.loop.controller.torque_limits()),
        "joint_limit_excess_rad": limit_excess(setup.robot, result).get("joint_limit_excess_rad", 0.0),
        "chattering_nm_per_s": tv,
        "condition_10_holds": condition_10.holds if condition_10 else None,
        "condition_10_margin": condition_10.margin if condition_10 else None,
        "preconditions_hold": all(c.holds for c in setup.preconditions) if setup.preconditions else None,
        "duration_s": T,
    }
    monitor = result.metadata.get("monitor", {})
    out["monitor_warning_time_s"] = monitor.get("warning_time_s")
    out["monitor_zero_time_s"] = monitor.get("margin_zero_time_s")
    out["estimate_converged_s"] = monitor.get("converged_s")
    out["estimate_final_error"] = monitor.get("final_error")
    passivity = result.metadata.get("passivity", {})
    out["passivity_warning_time_s"] = passivity.get("warning_time_s")
    out["passivity_every_step_warning_time_s"] = passivity.get("every_step_warning_time_s")
    out["Kp_added_n_per_m"] = result.metadata.get("adaptation", {}).get("Kp_added_n_per_m")
    return out


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2)))
