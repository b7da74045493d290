"""The gap between runs of one scenario on different plants: simulation against robot, path by path.

``pinforce compare SIM_RUN ROBOT_RUN ...`` takes the first run as the reference. Each other run is
sampled at the reference's times t_k within both runs' span (linear interpolation, so that a 1 ms
robot run and a 0.5 ms simulation line up), and the gap is, over those K samples,

    path   e_X,k = |X_k − X_ref,k|  [m]      (the tool's position, the task's axes)
    force  e_F,k = |F_k − F_ref,k|  [N]
    torque e_U,k = |U_k − U_ref,k|  [N·m]    (the law's command, all joints)

each reported as its rms (√(Σ e²/K)) and its max. Runs whose task or joint count differs have no
gap of that quantity (NaN, shown "-"). Figures: ``compare_path.png`` (the paths in the plane they
span most, the reference's Xd dashed) and ``compare_torques.png`` (each joint's U, run by run).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.files import atomic
from pinforce.simulation.result import Result

GAP_COLUMNS = (  # key, heading, scale, unit
    ("rms_path_gap_m", "rms path gap", 1e3, "mm"),
    ("max_path_gap_m", "max path gap", 1e3, "mm"),
    ("rms_force_gap_n", "rms force gap", 1.0, "N"),
    ("max_force_gap_n", "max force gap", 1.0, "N"),
    ("rms_torque_gap_nm", "rms torque gap", 1.0, "N·m"),
    ("max_torque_gap_nm", "max torque gap", 1.0, "N·m"),
)


def resample(result: Result, name: str, t: np.ndarray) -> np.ndarray:
    """The run's array ``name`` (N, k) at the times t (K,) [s], each column interpolated linearly."""
    values = np.asarray(getattr(result, name), dtype=float)
    return np.column_stack([np.interp(t, result.t, values[:, j]) for j in range(values.shape[1])])


def _norms(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(rms, max) over the samples of |a_k − b_k|; NaN when the shapes differ or there is none."""
    if a.shape != b.shape or a.size == 0:
        return math.nan, math.nan
    e = np.linalg.norm(a - b, axis=1)
    return float(np.sqrt(np.mean(e**2))), float(np.max(e))


def gap(reference: Result, other: Result) -> dict[str, float]:
    """The :data:`GAP_COLUMNS` figures of ``other`` against ``reference`` (SI), and the span compared."""
    t = reference.t[(reference.t >= other.t[0]) & (reference.t <= other.t[-1])] if len(other.t) else []
    t = np.asarray(t, dtype=float)
    out = {"compared_s": float(t[-1] - t[0]) if len(t) else 0.0}
    for key, name in (("path", "X"), ("force", "F"), ("torque", "U")):
        ours = np.asarray(getattr(reference, name))
        if len(t) == 0 or ours.ndim != 2 or np.asarray(getattr(other, name)).shape[1:] != ours.shape[1:]:
            rms = peak = math.nan
        else:
            rms, peak = _norms(resample(other, name, t), resample(reference, name, t))
        unit = {"path": "m", "force": "n", "torque": "nm"}[key]
        out[f"rms_{key}_gap_{unit}"], out[f"max_{key}_gap_{unit}"] = rms, peak
    return out


def gap_rows(labels: list[str], results: list[Result]) -> list[dict[str, Any]]:
    """One row per run after the first: its label, the first run's, and its gap to it."""
    reference = results[0]
    return [
        {
            "run": label,
            "against": labels[0],
            "plant": result.metadata.get("plant", ""),
            **gap(reference, result),
        }
        for label, result in zip(labels[1:], results[1:], strict=True)
    ]


def format_gaps(rows: list[dict[str, Any]]) -> str:
    """The gap rows as an aligned text table, in the units of :data:`GAP_COLUMNS`."""
    head = ["run", "against", "compared [s]"] + [f"{name} [{unit}]" for _, name, _, unit in GAP_COLUMNS]
    body = [
        [str(r["run"]), str(r["against"]), f"{r['compared_s']:.3f}"]
        + ["-" if math.isnan(r[key]) else f"{scale * r[key]:.2f}" for key, _, scale, _ in GAP_COLUMNS]
        for r in rows
    ]
    lines = [head, *body]
    widths = [max(len(line[i]) for line in lines) for i in range(len(head))]
    return "\n".join(
        "  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)).rstrip() for line in lines
    )


def plane_axes(Xd: np.ndarray) -> tuple[int, int]:
    """The two task axes along which the reference path spans most (its two largest ranges)."""
    if Xd.shape[1] < 2:
        return 0, 0
    spans = np.ptp(Xd, axis=0) if len(Xd) else np.zeros(Xd.shape[1])
    first, second = np.argsort(-spans, kind="stable")[:2]
    return int(min(first, second)), int(max(first, second))


def plot_paths(labels: list[str], results: list[Result], path: Path) -> None:
    """Each run's tool path X in the plane its reference spans most; the first run's Xd dashed."""
    from matplotlib.figure import Figure

    ref = results[0]
    i, j = plane_axes(np.asarray(ref.Xd))
    axis_names = ref.metadata.get("task_axes") or "xyz"
    fig = Figure(figsize=(5.6, 5.2))
    ax = fig.subplots()
    ax.plot(ref.Xd[:, i], ref.Xd[:, j], "k--", lw=1.0, label=f"Xd ({labels[0]})")
    for label, r in zip(labels, results, strict=True):
        ax.plot(r.X[:, i], r.X[:, j], label=label)
    ax.set_xlabel(f"{axis_names[i] if i < len(axis_names) else i} [m]")
    ax.set_ylabel(f"{axis_names[j] if j < len(axis_names) else j} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Tool paths")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    with atomic(path) as tmp:
        fig.savefig(tmp, dpi=120)


def plot_torques(labels: list[str], results: list[Result], path: Path) -> None:
    """Each joint's command U_i against time, one line per run (runs of other joint counts skipped)."""
    from matplotlib.figure import Figure

    n = results[0].U.shape[1] if results[0].U.ndim == 2 else 0
    fig = Figure(figsize=(7.0, 1.3 * max(n, 1) + 0.8))
    axs = np.atleast_1d(np.asarray(fig.subplots(max(n, 1), 1, sharex=True), dtype=object))
    for label, r in zip(labels, results, strict=True):
        if r.U.ndim == 2 and r.U.shape[1] == n:
            for k in range(n):
                axs[k].plot(r.t, r.U[:, k], label=label, lw=1.0)
    for k, ax in enumerate(axs):
        ax.set_ylabel(f"U{k + 1} [N·m]")
        ax.grid(alpha=0.3)
    axs[0].set_title("Joint torques")
    axs[0].legend(fontsize=8)
    axs[-1].set_xlabel("t [s]")
    fig.tight_layout()
    with atomic(path) as tmp:
        fig.savefig(tmp, dpi=120)
