"""The monitor's summary fields and warning lines, from the recorded terms of a run.

- ``monitor``: ``first_estimate_s`` (the first instant with an estimate),
  ``converged_s`` (the first instant from which every recorded stiffness estimate
  ``<x>_hat`` stays within ``TOLERANCE`` of its ``<x>_true`` to the end), ``final_error``
  (the largest relative error of those at the end),
  ``warning_time_s`` (the first instant the lower bound m̲ falls below
  ``monitor.threshold``), ``margin_zero_time_s`` (the first instant the estimated
  margin m̂ is ≤ 0), ``min_margin_low``, ``final_margin_hat`` and ``final_margin_true`` [N/m];
- ``passivity``: ``warning_time_s`` (the first instant E_observed < −``energy_threshold``),
  ``min_energy_j``, and ``every_step_warning_time_s``, the same for the observer run on every
  recorded step (:func:`~pinforce.monitoring.passivity.observed_at_every_step`), if given;
- ``adaptation``: ``Kp_added_n_per_m`` (the final δ), ``Kv_scale`` (the final s).

Times are NaN when the event does not happen; a section is absent when its table is off.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pinforce.simulation.result import Result

TOLERANCE = 0.05  # relative error of an estimate counted as converged
STIFFNESS = ("Ke", "k")  # the estimated quantities that are stiffnesses, by the estimators' names


def first_time(t: np.ndarray, condition: np.ndarray) -> float:
    """The first t [s] where ``condition`` holds; NaN if it never does."""
    hits = np.flatnonzero(condition)
    return float(t[hits[0]]) if len(hits) else math.nan


def _last(x: np.ndarray) -> float:
    return float(x[-1]) if len(x) else math.nan


def _min(x: np.ndarray) -> float:
    finite = x[np.isfinite(x)]
    return float(finite.min()) if len(finite) else math.nan


def relative_error(terms: dict[str, np.ndarray]) -> np.ndarray:
    """max over the recorded stiffness estimates of |x̂ − x| / |x| per sample (N,); NaN without an estimate."""
    errors = [
        np.abs(terms[f"{x}_hat"] - terms[f"{x}_true"]) / np.abs(terms[f"{x}_true"])
        for x in STIFFNESS
        if f"{x}_hat" in terms
    ]
    if not errors:
        return np.full(len(next(iter(terms.values()))), math.nan)
    return np.max(np.column_stack([e.reshape(len(e), -1) for e in errors]), axis=1)


def converged_time(t: np.ndarray, error: np.ndarray, tolerance: float = TOLERANCE) -> float:
    """The first t [s] from which ``error`` stays ≤ tolerance to the end (NaN counts as not); NaN if none."""
    outside = np.flatnonzero(~(error <= tolerance))
    if len(outside) == 0:
        return float(t[0]) if len(t) else math.nan
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < len(t) else math.nan


def monitor_summary(
    result: Result, params: dict[str, dict[str, Any]], every_step: np.ndarray | None = None
) -> dict[str, Any]:
    """The summary sections of the module (only those whose table is enabled and recorded);
    ``every_step`` is E_observed at every recorded step [J], if computed."""
    t, terms, out = result.t, result.terms, {}
    if params["monitor"]["enabled"] and "margin_low" in terms:
        low, hat = terms["margin_low"], terms["margin_hat"]
        with np.errstate(invalid="ignore", divide="ignore"):
            error = relative_error(terms)
            out["monitor"] = {
                "threshold": params["monitor"]["threshold"],
                "first_estimate_s": first_time(t, np.isfinite(hat)),
                "converged_s": converged_time(t, error),
                "final_error": _last(error),
                "warning_time_s": first_time(t, low < params["monitor"]["threshold"]),
                "margin_zero_time_s": first_time(t, hat <= 0.0),
                "min_margin_low": _min(low),
                "final_margin_hat": _last(hat),
                "final_margin_true": _last(terms["margin_true"]),
            }
    if params["passivity"]["enabled"] and "E_observed" in terms:
        E, threshold = terms["E_observed"], params["passivity"]["energy_threshold"]
        out["passivity"] = {
            "energy_threshold_j": threshold,
            "warning_time_s": first_time(t, E < -threshold),
            "min_energy_j": _min(E),
        }
        if every_step is not None:
            out["passivity"]["every_step_warning_time_s"] = first_time(t, every_step < -threshold)
    if params["adaptation"]["enabled"] and "Kp_added" in terms:
        out["adaptation"] = {
            "Kp_added_n_per_m": _last(terms["Kp_added"]),
            "Kv_scale": _last(terms["Kv_scale"]),
        }
    return out


def _happened(time: float | None) -> bool:
    """Whether an event time is set: not NaN (in memory) nor None (read back from JSON)."""
    return time is not None and math.isfinite(time)


def warning_lines(summary: dict[str, Any]) -> list[str]:
    """The terminal's warning lines for a run's summary (none if nothing was flagged)."""
    lines = []
    mon = summary.get("monitor") or {}
    if _happened(mon.get("warning_time_s")):
        zero = mon["margin_zero_time_s"]
        crossing = (
            f"; the estimated margin crosses zero at t = {zero:.3f} s"
            if _happened(zero)
            else "; the estimated margin stays positive"
        )
        lines.append(
            f"warning: condition (10) with the estimated stiffness: the margin's lower bound fell below "
            f"{mon['threshold']:g} N/m at t = {mon['warning_time_s']:.3f} s{crossing}"
        )
    pas = summary.get("passivity") or {}
    for key, what in (("warning_time_s", ""), ("every_step_warning_time_s", " run on every step")):
        if _happened(pas.get(key)):
            lines.append(
                f"warning: passivity observer{what}: the loop generated more than "
                f"{pas['energy_threshold_j']:g} J by t = {pas[key]:.3f} s"
            )
    return lines
