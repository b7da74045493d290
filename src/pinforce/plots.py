"""Figures of a run: the paper's Fig. 1 (path) and Fig. 2 (torques), and error/force."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pinforce.environments import CircularWall, Environment
from pinforce.result import Result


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
