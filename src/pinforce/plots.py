"""Figures of a run: the paper's Fig. 1 (path) and Fig. 2 (torques), and error/force."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pinforce.environments import CircularWall, Environment, PlaneWall
from pinforce.result import Result
from pinforce.trajectory_3d import Circle3D, plane_basis


def plot_path(result: Result, axes_names: str, environment: Environment | None, path: Path) -> None:
    """Fig. 1: the end-effector path against the desired circle (and the wall, if any)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    if isinstance(environment, CircularWall):
        phi = np.linspace(0.0, 2.0 * np.pi, 721)
        c, R = environment.center, environment.radius
        ax.fill(
            np.concatenate([c[0] + R * np.cos(phi), c[0] + 1.15 * R * np.cos(phi[::-1])]),
            np.concatenate([c[1] + R * np.sin(phi), c[1] + 1.15 * R * np.sin(phi[::-1])]),
            color="0.85",
            label="wall",
            zorder=0,
        )
    ax.plot(result.Xd[:, 0], result.Xd[:, 1], "k--", lw=1.2, label="desired $X_d$")
    ax.plot(result.X[:, 0], result.X[:, 1], "C3", lw=1.6, label="end effector $X$")
    ax.plot(*result.X[0], "o", color="C2", label="start")
    ax.plot(*result.X[-1], "s", color="C0", label="end")
    pad = 0.08
    lo = np.minimum(result.X.min(0), result.Xd.min(0)) - pad
    hi = np.maximum(result.X.max(0), result.Xd.max(0)) + pad
    if isinstance(environment, PlaneWall) and environment.p == 2:
        _shade_line_wall(ax, environment, lo, hi)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel(f"{axes_names[0]} [m]")
    ax.set_ylabel(f"{axes_names[1]} [m]")
    ax.set_title("End-effector path (Fig. 1)")
    ax.legend(loc="lower center", fontsize=8, ncol=3)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _shade_line_wall(ax: plt.Axes, wall: PlaneWall, lo: np.ndarray, hi: np.ndarray) -> None:
    """The solid side of a 2-D plane wall (a line) over the box [lo, hi], shaded."""
    n, P = wall.normal, wall.point
    along = np.array([-n[1], n[0]])
    span = 2.0 * float(np.linalg.norm(hi - lo)) + float(np.linalg.norm(P - lo))
    a, b = P - span * along, P + span * along
    ax.fill(
        [a[0], b[0], b[0] - span * n[0], a[0] - span * n[0]],
        [a[1], b[1], b[1] - span * n[1], a[1] - span * n[1]],
        color="0.85",
        label="wall",
        zorder=0,
    )


def plot_torques(result: Result, joint_names: list[str], path: Path) -> None:
    """Fig. 2: the joint torques U of law (8) against time."""
    n = result.U.shape[1]
    fig, axs = plt.subplots(n, 1, figsize=(6.4, 1.6 + 1.3 * n), sharex=True, squeeze=False)
    for i, ax in enumerate(axs[:, 0]):
        ax.plot(result.t, result.U[:, i], "C0", lw=1.4, label="U")
        ax.plot(result.t, result.U_robust[:, i], "C1", lw=0.9, label="robust term")
        ax.set_ylabel(f"{joint_names[i]}\n[N·m]")
        ax.grid(alpha=0.3)
    axs[0, 0].legend(fontsize=8, loc="upper right")
    axs[0, 0].set_title("Joint torques of law (8) (Fig. 2)")
    axs[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_error_force(result: Result, path: Path) -> None:
    """Tracking error |Xd − X|, contact force |F|, and σ (9) against time."""
    fig, axs = plt.subplots(3, 1, figsize=(6.4, 6.0), sharex=True)
    axs[0].plot(result.t, 1e3 * result.error, "C3")
    axs[0].set_ylabel("|Xd − X| [mm]")
    axs[0].set_title("Tracking error, contact force and sliding variable")
    axs[1].plot(result.t, result.force_magnitude, "C0")
    axs[1].set_ylabel("|F| [N]")
    axs[2].plot(result.t, result.sigma, "C2")
    axs[2].set_ylabel("σ (9) [m/s]")
    axs[2].set_xlabel("t [s]")
    for ax in axs:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_path_in_plane(
    result: Result, circle: Circle3D | None, environment: Environment | None, path: Path
) -> None:
    """Fig. 1 for a 3-D task: the path in the circle's plane, and its height above a plane wall.

    Left: X and Xd projected onto the plane's in-plane axes (u, w) (:func:`plane_basis`).
    Right: the signed distance of X and Xd to the wall's surface against time, with
    the solid shaded; or, without a plane wall, the out-of-plane coordinate.
    """
    if circle is not None:
        center, u, w, n = circle.center, circle.u, circle.w, circle.normal
    else:  # a segment, say: the plane of the first two task axes through the start
        center, (u, w, n) = result.Xd[0], plane_basis([0.0, 0.0, 1.0])
    wall = environment if isinstance(environment, PlaneWall) else None
    fig, (ax, side) = plt.subplots(1, 2, figsize=(10.0, 4.4), gridspec_kw={"width_ratios": [1.0, 1.3]})
    rel, rel_d = result.X - center, result.Xd - center
    ax.plot(rel_d @ u, rel_d @ w, "k--", lw=1.2, label="desired $X_d$")
    ax.plot(rel @ u, rel @ w, "C3", lw=1.4, label="end effector $X$")
    ax.plot(rel[0] @ u, rel[0] @ w, "o", color="C2", label="start")
    ax.plot(rel[-1] @ u, rel[-1] @ w, "s", color="C0", label="end")
    ax.set_aspect("equal")
    ax.set_xlabel(f"u = {_vec(u)} [m]")
    ax.set_ylabel(f"w = {_vec(w)} [m]")
    ax.set_title("Path in the circle's plane (Fig. 1)")
    ax.legend(loc="upper right", fontsize=7)
    ax.grid(alpha=0.3)
    if wall is not None:
        height, height_d = -wall.penetration(result.X), -wall.penetration(result.Xd)
        label = "height above the wall surface [mm]"
    else:
        height, height_d = rel @ n, rel_d @ n
        label = f"along n = {_vec(n)} [mm]"
    side.plot(result.t, 1e3 * height_d, "k--", lw=1.2, label="desired $X_d$")
    side.plot(result.t, 1e3 * height, "C3", lw=1.4, label="end effector $X$")
    lo = 1e3 * min(float(np.min(height)), float(np.min(height_d)))
    hi = 1e3 * max(float(np.max(height)), float(np.max(height_d)))
    pad = 0.25 * max(hi - lo, 1.0)
    if wall is not None:
        side.axhspan(lo - pad, 0.0, color="0.85", label="wall (solid)", zorder=0)
        side.axhline(0.0, color="0.4", lw=1.0)
    side.set_ylim(lo - pad, max(hi, 0.0) + pad)
    side.set_xlabel("t [s]")
    side.set_ylabel(label)
    side.set_title("Across the plane: pressing into the wall")
    side.legend(loc="lower right", fontsize=7)
    side.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.2g}" for x in np.where(np.abs(v) < 1e-12, 0.0, v)) + ")"
