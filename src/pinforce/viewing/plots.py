"""Figures of a run: the paper's Fig. 1 (path) and Fig. 2 (torques), error/force with the law's terms,
the joints, and a pose task's orientation error.

Figures are made with matplotlib's object interface (``Figure``), so no backend is
chosen and importing pinforce has no side effect. They ask the environment what to
draw (its penetration depth) and the controller which terms it computed; each is
titled with the controller actually run. Each is laid out at fixed margins and drawn
once (:mod:`pinforce.viewing.canvas`); labels are plain text (Xd, not TeX's X_d),
since the first mathtext label of a process costs more than a figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from pinforce.control.base import Term
from pinforce.simulation.result import Result
from pinforce.viewing.canvas import Margins
from pinforce.viewing.canvas import save as _save
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Plane
from pinforce.world.trajectories.circle3d import plane_basis

GRID = 400  # samples per side of the grid on which a 2-D wall's solid side is shaded
# What the paper (Section 4) states of its figures of this scenario: words, no numbers to set beside ours.
PAPER_FIG1 = (
    "The paper's Fig. 1 (Section 4) shows its 3-DOF arm's path against the constrained circle, in words "
    "only: it states no numbers (no error, no scale) to set beside this one."
)
PAPER_FIG2 = (
    "The paper's Fig. 2 (Section 4) shows 'the smooth profile' of its three torques, in words only: it "
    "states no values (no peak, no scale) to set beside these."
)
EXPECTED_FORCE = "expected: nominal Ke × depth of Xd (law (8) has no force setpoint)"
FORCE_SETPOINT = "setpoint of the law (force/position control)"
TWO_LINE_YLABELS = Margins(left=0.95)  # a joint's name over its unit


def plot_path(result: Result, axes_names: str, environment: Environment, path: Path, title: str) -> None:
    """Fig. 1: the end-effector path against the desired one, over the environment's solid side."""
    fig = Figure(figsize=(6.4, 4.2))
    ax = fig.subplots()
    pad = 0.08
    lo = np.minimum(result.X.min(0), result.Xd.min(0)) - pad
    hi = np.maximum(result.X.max(0), result.Xd.max(0)) + pad
    _shade_solid(ax, environment, lo, hi)
    ax.plot(result.Xd[:, 0], result.Xd[:, 1], "k--", lw=1.2, label="desired Xd")
    ax.plot(result.X[:, 0], result.X[:, 1], "C3", lw=1.6, label="end effector X")
    ax.plot(*result.X[0], "o", color="C2", label="start")
    ax.plot(*result.X[-1], "s", color="C0", label="end")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel(f"{axes_names[0]} [m]")
    ax.set_ylabel(f"{axes_names[1]} [m]")
    ax.set_title(f"End-effector path (Fig. 1)\nunder {title}", fontsize=10)
    ax.legend(loc="lower center", fontsize=8, ncol=3)
    ax.grid(alpha=0.3)
    _save(fig, path, PAPER_FIG1, Margins(left=0.8, top=0.58), apart=ax)


def _shade_solid(ax: Axes, environment: Environment, lo: np.ndarray, hi: np.ndarray) -> None:
    """Shade where the environment's penetration depth is positive, over the box [lo, hi]."""
    xs, ys = np.linspace(lo[0], hi[0], GRID), np.linspace(lo[1], hi[1], GRID)
    xx, yy = np.meshgrid(xs, ys)
    depth = environment.penetration(np.stack([xx.ravel(), yy.ravel()], axis=1))
    if depth is None or not np.any(depth > 0.0):
        return
    grid = depth.reshape(xx.shape)
    ax.contourf(xx, yy, grid, levels=[0.0, float(depth.max())], colors=["0.85"])
    ax.contour(xx, yy, grid, levels=[0.0], colors=["0.35"], linewidths=1.2)
    ax.fill([], [], color="0.85", label=f"{environment.title} (solid)")
    ax.plot([], [], color="0.35", lw=1.2, label="its surface")


def plot_torques(
    result: Result,
    joint_names: list[str],
    terms: Sequence[Term],
    path: Path,
    title: str,
    motion_end: float | None = None,
) -> None:
    """Fig. 2: the joint torques U against time, with the law's per-joint terms."""
    n = result.U.shape[1]
    joint_terms = [t for t in terms if t.size == "n" and t.name in result.terms]
    fig = Figure(figsize=(6.4, 1.6 + 1.3 * n))
    axs = fig.subplots(n, 1, sharex=True, squeeze=False)
    for i, ax in enumerate(axs[:, 0]):
        ax.plot(result.t, result.U[:, i], "C0", lw=1.4, label="U")
        for k, term in enumerate(joint_terms):
            ax.plot(result.t, result.terms[term.name][:, i], f"C{k + 1}", lw=0.9, label=term.name)
        ax.set_ylabel(f"{joint_names[i]}\n[N·m]")
        ax.grid(alpha=0.3)
        _mark_end(ax, motion_end, float(result.t[-1]))
    lo, hi = axs[0, 0].get_ylim()
    axs[0, 0].set_ylim(lo, hi + 0.5 * (hi - lo))  # room above the curves for the legend
    axs[0, 0].legend(fontsize=7, loc="upper right", ncol=min(4, 2 + len(joint_terms)))
    axs[0, 0].set_title(f"Joint torques (Fig. 2)\nof {title}", fontsize=10)
    axs[-1, 0].set_xlabel("t [s]")
    _save(fig, path, PAPER_FIG2, TWO_LINE_YLABELS)


def plot_error_force(
    result: Result,
    terms: Sequence[Term],
    path: Path,
    title: str,
    force_target: np.ndarray | None = None,
    motion_end: float | None = None,
    force_setpoint: bool = False,
) -> None:
    """Tracking error |Xd − X|, contact force |F| against the force the run should press with
    (dashed: the law's setpoint if ``force_setpoint``, else the force a designer expects, nominal
    stiffness × the depth of Xd), and each scalar or per-axis term of the law; the settling after the
    motion shaded."""
    shown = [t for t in terms if t.size in ("1", "p", "task") and t.name in result.terms]
    fig = Figure(figsize=(6.4, 4.0 + 2.0 * len(shown)))
    axs = fig.subplots(2 + len(shown), 1, sharex=True)
    axs[0].plot(result.t, 1e3 * result.error, "C3")
    axs[0].set_ylabel("|Xd − X| [mm]")
    axs[0].set_title(f"Tracking error, contact force and the terms\nof {title}", fontsize=10)
    axs[1].plot(result.t, result.force_magnitude, "C0", label="|F|")
    if force_target is not None and np.isfinite(force_target).any():
        label = FORCE_SETPOINT if force_setpoint else EXPECTED_FORCE
        axs[1].plot(result.t, force_target, "k--", lw=1.0, label=label)
    axs[1].set_ylabel("|F| [N]")
    for ax, term in zip(axs[2:], shown, strict=True):
        values = result.terms[term.name]
        ax.plot(result.t, values, "C2", lw=1.0)
        ax.set_ylabel(f"{term.name} [{term.unit}]" if term.unit else term.name)
        ax.text(0.01, 0.95, term.doc, transform=ax.transAxes, fontsize=7, va="top")
    axs[-1].set_xlabel("t [s]")
    for ax in axs:
        ax.grid(alpha=0.3)
        _mark_end(ax, motion_end, float(result.t[-1]))
    shown_force = [result.force_magnitude, *([] if force_target is None else [force_target])]
    top = max(float(np.nanmax(f)) if np.isfinite(f).any() else 0.0 for f in shown_force)
    if top > 0.0:  # room above the curves for the legend
        axs[1].set_ylim(0.0, 1.7 * top)
    axs[1].legend(fontsize=7, loc="upper right")
    _save(fig, path, margins=Margins(left=0.85))


def plot_joints(
    result: Result,
    joint_names: list[str],
    limits: tuple[np.ndarray, np.ndarray],
    self_motion: np.ndarray | None,
    path: Path,
    title: str,
    motion_end: float | None = None,
) -> None:
    """q against the URDF's position limits (dashed), q̇, and the self-motion speed |(I − J⁺J) q̇|
    of a redundant arm."""
    rows = 3 if self_motion is not None else 2
    fig = Figure(figsize=(6.4, 2.0 + 1.9 * rows))
    axs = fig.subplots(rows, 1, sharex=True)
    lower, upper = limits
    for i, name in enumerate(joint_names):
        (line,) = axs[0].plot(result.t, result.q[:, i], lw=1.2, label=name)
        for bound in (lower[i], upper[i]):
            if np.isfinite(bound):
                axs[0].axhline(bound, color=line.get_color(), ls="--", lw=0.8)
        axs[1].plot(result.t, result.v[:, i], lw=1.0, color=line.get_color())
    axs[0].set_ylabel("q [rad]")
    axs[0].set_title(f"Joints, with their limits dashed\nunder {title}", fontsize=10)
    axs[1].set_ylabel("q̇ [rad/s]")
    if self_motion is not None:
        axs[2].plot(result.t, self_motion, "C7")
        axs[2].set_ylabel("|(I − J⁺J) q̇|\n[rad/s]")
    axs[-1].set_xlabel("t [s]")
    for ax in axs:
        ax.grid(alpha=0.3)
        _mark_end(ax, motion_end, float(result.t[-1]))
    axs[0].legend(fontsize=7, ncol=min(4, len(joint_names) + 1), loc="upper right")
    _save(fig, path, margins=TWO_LINE_YLABELS)


def plot_orientation(
    result: Result, rotation_axes: str, path: Path, title: str, motion_end: float | None = None
) -> None:
    """A pose task's orientation error in degrees: the angle of R_d Rᵀ, and the three world-aligned
    components of log(R_d Rᵀ), the ones the task does not hold (not in ``rotation_axes``) dotted;
    the settling after the motion shaded."""
    e_R, angle = result.orientation_error, result.orientation_angle
    if e_R is None or angle is None:
        raise ValueError("the run recorded no orientation error (not a pose task)")
    fig = Figure(figsize=(6.4, 5.2))
    axs = fig.subplots(2, 1, sharex=True)
    axs[0].plot(result.t, np.degrees(angle), "C3", label="∠(R_d Rᵀ)")
    axs[0].set_ylabel("∠(R_d Rᵀ) [deg]")
    axs[0].set_title(f"Orientation error (pose task)\nof {title}", fontsize=10)
    for i, axis in enumerate("xyz"):
        held = axis in rotation_axes
        label = f"about world {axis}" + ("" if held else " (not held)")
        axs[1].plot(result.t, np.degrees(e_R[:, i]), f"C{i}", ls="-" if held else ":", lw=1.2, label=label)
    axs[1].axhline(0.0, color="0.4", lw=0.8)
    axs[1].set_ylabel("log(R_d Rᵀ) [deg]")
    axs[-1].set_xlabel("t [s]")
    for ax in axs:
        ax.grid(alpha=0.3)
        _mark_end(ax, motion_end, float(result.t[-1]))
    axs[1].legend(fontsize=8, loc="best", ncol=3)
    _save(fig, path, margins=Margins(left=0.85))


def _mark_end(ax: Axes, motion_end: float | None, t_end: float) -> None:
    """The time after the motion (settling) lightly shaded, if the run lasts beyond it, and named for a
    legend drawn after it."""
    if motion_end is not None and 0.0 < motion_end < t_end:
        label = f"shaded: after the motion (t > {motion_end:g} s), settling"
        ax.axvspan(motion_end, t_end, color="0.5", alpha=0.08, lw=0, label=label)


def plot_path_in_plane(
    result: Result, plane: Plane | None, environment: Environment, path: Path, title: str
) -> None:
    """Fig. 1 for a 3-D task: the path in its plane, and its height above the environment's surface.

    Left: X and Xd projected onto the plane's axes (u, w): the trajectory's plane, or
    else the horizontal plane through the start. Right: the signed distance of X and
    Xd to the surface against time, with the solid shaded; or, for an environment
    without a surface, the coordinate across the plane.
    """
    if plane is None:
        u, w, n = plane_basis([0.0, 0.0, 1.0])
        plane = Plane(result.Xd[0], u, w, n)
    center, u, w, n = plane
    fig = Figure(figsize=(10.0, 4.4))
    ax, side = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.3]})
    rel, rel_d = result.X - center, result.Xd - center
    ax.plot(rel_d @ u, rel_d @ w, "k--", lw=1.2, label="desired Xd")
    ax.plot(rel @ u, rel @ w, "C3", lw=1.4, label="end effector X")
    ax.plot(rel[0] @ u, rel[0] @ w, "o", color="C2", label="start")
    ax.plot(rel[-1] @ u, rel[-1] @ w, "s", color="C0", label="end")
    ax.set_aspect("equal")
    ax.set_xlabel(f"u = {_vec(u)} [m]")
    ax.set_ylabel(f"w = {_vec(w)} [m]")
    ax.set_title(f"Path in its plane (Fig. 1)\nunder {title}", fontsize=9)
    ax.legend(loc="upper right", fontsize=7)
    ax.grid(alpha=0.3)
    depth, depth_d = environment.penetration(result.X), environment.penetration(result.Xd)
    if depth is not None and depth_d is not None:
        height, height_d = -depth, -depth_d
        label = f"height above the {environment.title} [mm]"
    else:
        height, height_d = rel @ n, rel_d @ n
        label = f"along n = {_vec(n)} [mm]"
    side.plot(result.t, 1e3 * height_d, "k--", lw=1.2, label="desired Xd")
    side.plot(result.t, 1e3 * height, "C3", lw=1.4, label="end effector X")
    lo = 1e3 * min(float(np.min(height)), float(np.min(height_d)))
    hi = 1e3 * max(float(np.max(height)), float(np.max(height_d)))
    pad = 0.25 * max(hi - lo, 1.0)
    if depth is not None:
        side.axhspan(lo - pad, 0.0, color="0.85", label=f"{environment.title} (solid)", zorder=0)
        side.axhline(0.0, color="0.4", lw=1.0)
    side.set_ylim(lo - pad, max(hi, 0.0) + pad)
    side.set_xlabel("t [s]")
    side.set_ylabel(label)
    side.set_title("Across the plane: pressing into the surface", fontsize=9)
    side.legend(loc="lower right", fontsize=7)
    side.grid(alpha=0.3)
    _save(fig, path, PAPER_FIG1, Margins(left=0.85, wgap=1.0), apart=ax)


def _vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.2g}" for x in np.where(np.abs(v) < 1e-12, 0.0, v)) + ")"
