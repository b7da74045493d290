"""The monitor's figure: the estimate against the truth with its band, the margin of (10) with its
lower bound, the energy of the passivity observer, and the gains if adapted.

It reads the recorded terms by the estimators' convention (``<x>_hat``, ``<x>_sd``,
``<x>_true``), so an estimator of the user's own is drawn too.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from pinforce.simulation.result import Result
from pinforce.viewing.canvas import Margins, save
from pinforce.viewing.plots import _mark_end


def estimated_quantities(terms: dict[str, np.ndarray]) -> list[str]:
    """The x of every ``<x>_hat`` recorded with its ``<x>_sd`` and ``<x>_true``."""
    return [
        n[:-4] for n in terms if n.endswith("_hat") and n[:-4] + "_sd" in terms and n[:-4] + "_true" in terms
    ]


def plot_monitor(
    result: Result, path: Path, title: str, motion_end: float | None = None, z: float = 3.0
) -> None:
    """The panels of the module that the run recorded, against time."""
    terms, t = result.terms, result.t
    panels: list[str] = [*estimated_quantities(terms)]
    panels += [name for name in ("margin_low", "E_observed", "Kp_added") if name in terms]
    fig = Figure(figsize=(7.0, 2.2 * len(panels) + 0.6))
    axs = np.atleast_1d(fig.subplots(len(panels), 1, sharex=True))
    for ax, panel in zip(axs, panels, strict=True):
        if panel == "margin_low":
            _margin(ax, t, terms)
        elif panel == "E_observed":
            for name, style in (("E_controller", "C0"), ("E_environment", "C2"), ("E_observed", "k")):
                ax.plot(t, terms[name], style, lw=1.4 if name == "E_observed" else 1.0, label=name)
            ax.axhline(0.0, color="0.4", lw=0.8)
            ax.set_ylabel("energy [J]")
            ax.set_title("Passivity observer: energy absorbed through the ports", fontsize=9)
        elif panel == "Kp_added":
            ax.plot(t, terms["Kp_added"], "C4", label="δ added to Kp [N/m]")
            ax.set_ylabel("δ [N/m]")
            twin = ax.twinx()
            twin.plot(t, terms["Kv_scale"], "C5--", label="s on Kv")
            twin.set_ylabel("s")
            ax.set_title("Adapted gains", fontsize=9)
        else:
            _estimate(ax, t, terms, panel, z)
        ax.legend(loc="best", fontsize=7)
        ax.grid(alpha=0.3)
        _mark_end(ax, motion_end, float(t[-1]))
    axs[-1].set_xlabel("t [s]")
    fig.suptitle(f"Monitor of condition (10)\n{title}", fontsize=10)
    twin = "Kp_added" in panels  # the scale on Kv has its axis on the right
    save(fig, path, margins=Margins(left=0.9, right=0.8 if twin else 0.2, top=0.9, hgap=0.5))


def _estimate(ax: Axes, t: np.ndarray, terms: dict[str, np.ndarray], x: str, z: float) -> None:
    hat, sd, true = (np.atleast_2d(terms[f"{x}_{s}"].T).T for s in ("hat", "sd", "true"))
    for i in range(hat.shape[1]):
        label = x if hat.shape[1] == 1 else f"{x}[{i}]"
        ax.plot(t, true[:, i], f"C{i}--", lw=1.0, label=f"{label} true")
        ax.plot(t, hat[:, i], f"C{i}", lw=1.4, label=f"{label} estimate")
        ax.fill_between(t, hat[:, i] - z * sd[:, i], hat[:, i] + z * sd[:, i], color=f"C{i}", alpha=0.2, lw=0)
    ax.set_ylabel(f"{x} [{'N·s/m' if x.startswith('b') else 'N/m'}]")
    ax.set_title(f"Estimate of {x} against the truth (band ±{z:g} sd)", fontsize=9)


def _margin(ax: Axes, t: np.ndarray, terms: dict[str, np.ndarray]) -> None:
    ax.plot(t, terms["margin_true"], "k--", lw=1.0, label="true margin")
    ax.plot(t, terms["margin_hat"], "C3", lw=1.4, label="estimated margin")
    ax.plot(t, terms["margin_low"], "C1", lw=1.0, label="lower bound")
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_ylabel("margin of (10) [N/m]")
    ax.set_title("λ_min(Kp − K̂e): margin of condition (10)", fontsize=9)
