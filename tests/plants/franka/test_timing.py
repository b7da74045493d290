"""The cycle timing's summary: percentiles, deadline misses, the period between reads and the success
rate, from cycles given by hand."""

from __future__ import annotations

import numpy as np
import pytest

from pinforce.plants.franka.timing import CycleTimes


def test_the_summary_gives_percentiles_misses_periods_and_success() -> None:
    times = CycleTimes(deadline=5e-4)
    compute = 1e-4 * np.arange(1, 11) - 5e-5  # [s]: 0.05 to 0.95 ms, 5 of them beyond 0.5 ms
    wall = 0.0
    for k, c in enumerate(compute):
        times.read(wall, None if k == 0 else wall - 1e-3 * (1 + k % 2), 1e-3, 1.0 - 0.01 * k)
        times.computed(float(c))
        wall += 1e-3
    s = times.summary()
    assert s["cycles"] == 10 and s["deadline_misses"] == int(np.count_nonzero(compute > 5e-4)) == 5
    assert s["compute_time_s"]["p50"] == pytest.approx(np.percentile(compute, 50), rel=1e-12)
    assert s["compute_time_s"]["max"] == pytest.approx(9.5e-4, rel=1e-12)
    assert s["cycle_period_s"]["max"] == pytest.approx(2e-3, rel=1e-12)  # the first read has no period
    assert s["cycle_period_s"]["p50"] == pytest.approx(np.median([1e-3 * (1 + k % 2) for k in range(1, 10)]))
    assert s["command_success_rate"] == {"min": pytest.approx(0.91), "last": pytest.approx(0.91)}


def test_nothing_measured_is_null_not_zero() -> None:
    s = CycleTimes(deadline=5e-4).summary()
    assert s["cycles"] == 0 and s["compute_time_s"] == {"p50": None, "p99": None, "max": None}
    assert s["command_success_rate"] == {"min": None, "last": None}
