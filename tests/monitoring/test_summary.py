"""The summary fields and the warning lines, from recorded terms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinforce.monitoring.summary import first_time, monitor_summary, warning_lines
from pinforce.simulation.result import Result

PARAMS = {
    "monitor": {"enabled": True, "threshold": 10.0},
    "passivity": {"enabled": True, "energy_threshold": 0.01},
    "adaptation": {"enabled": False},
}


def _margins(N: int = 6) -> dict[str, np.ndarray]:
    return {name: np.full(N, 100.0) for name in ("margin_hat", "margin_low", "margin_true")}


def _result(terms: dict[str, np.ndarray]) -> Result:
    N = len(next(iter(terms.values())))
    z = np.zeros((N, 2))
    return Result(np.arange(N) * 0.1, z, z, z, z, z, z, z, z, 0.1, "rk4", terms=terms)


def test_first_time() -> None:
    t = np.array([0.0, 0.1, 0.2])
    assert first_time(t, np.array([False, True, True])) == 0.1
    assert math.isnan(first_time(t, np.zeros(3, bool)))


def test_times_and_lines() -> None:
    nan = math.nan
    terms = {
        "margin_hat": np.array([nan, 100.0, 40.0, -5.0, -50.0]),
        "margin_low": np.array([nan, 90.0, 5.0, -20.0, -60.0]),
        "margin_true": np.full(5, -50.0),
        "E_observed": np.array([0.0, 0.1, 0.05, -0.02, -0.1]),
    }
    s = monitor_summary(_result(terms), PARAMS, every_step=np.array([0.0, -0.02, -0.03, 0.0, 0.0]))
    assert s["passivity"]["every_step_warning_time_s"] == 0.1
    assert s["monitor"]["first_estimate_s"] == 0.1
    assert s["monitor"]["warning_time_s"] == 0.2
    assert s["monitor"]["margin_zero_time_s"] == 0.30000000000000004
    assert s["passivity"]["warning_time_s"] == 0.30000000000000004
    assert "adaptation" not in s
    lines = warning_lines(s)
    assert len(lines) == 3
    assert "fell below 10 N/m at t = 0.200 s" in lines[0] and "crosses zero at t = 0.300 s" in lines[0]
    assert "passivity observer" in lines[1] and "every step" in lines[2] and "t = 0.100 s" in lines[2]


def test_no_warning_no_line() -> None:
    terms = {
        "margin_hat": np.full(5, 100.0),
        "margin_low": np.full(5, 90.0),
        "margin_true": np.full(5, 100.0),
        "E_observed": np.full(5, 0.5),
    }
    s = monitor_summary(_result(terms), PARAMS)
    assert math.isnan(s["monitor"]["warning_time_s"])
    assert warning_lines(s) == []
    assert warning_lines({"monitor": {**s["monitor"], "warning_time_s": None}}) == []  # read back from JSON


def test_convergence_time_and_final_error() -> None:
    from pinforce.monitoring.summary import converged_time, relative_error

    t = np.arange(6) * 0.1
    terms = {
        "k_hat": np.array([math.nan, 50.0, 96.0, 104.0, 101.0, 100.0]),
        "k_true": np.full(6, 100.0),
    }
    error = relative_error(terms)
    np.testing.assert_allclose(error[1:], [0.5, 0.04, 0.04, 0.01, 0.0])
    assert converged_time(t, error) == pytest.approx(0.2)
    assert math.isnan(converged_time(t, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5])))
    s = monitor_summary(_result({**terms, **_margins()}), PARAMS)["monitor"]
    assert s["converged_s"] == pytest.approx(0.2) and s["final_error"] == 0.0
