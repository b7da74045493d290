"""The monitor's figure draws what was recorded, by the estimators' naming convention."""

from __future__ import annotations

import math

import numpy as np

from pinforce.monitoring.figure import estimated_quantities, plot_monitor
from pinforce.simulation.result import Result


def test_estimated_quantities_follow_the_convention() -> None:
    terms = {n: np.zeros(3) for n in ("k_hat", "k_sd", "k_true", "b_hat", "b_sd", "margin_hat")}
    assert estimated_quantities(terms) == ["k"]


def test_figure_is_written_with_a_panel_per_recorded_quantity(tmp_path) -> None:
    N = 50
    t = np.linspace(0.0, 1.0, N)
    z = np.zeros((N, 2))
    ramp = np.where(t > 0.1, 150.0, math.nan)
    terms = {
        "Ke_hat": np.stack([ramp, ramp], 1),
        "Ke_sd": np.ones((N, 2)),
        "Ke_true": np.full((N, 2), 150.0),
        "margin_hat": ramp,
        "margin_low": ramp - 3.0,
        "margin_true": np.full(N, 150.0),
        "E_controller": t,
        "E_environment": -t,
        "E_observed": 0.0 * t,
        "Kp_added": 10 * t,
        "Kv_scale": 1 + t,
    }
    result = Result(t, z, z, z, z, z, z, z, z, 0.02, "rk4", terms=terms)
    path = tmp_path / "fig5_monitor.png"
    plot_monitor(result, path, "test", motion_end=0.8)
    assert path.stat().st_size > 10_000
