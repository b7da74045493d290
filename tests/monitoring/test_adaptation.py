"""The gain schedule: what it adds, how fast, up to where."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinforce.errors import InvalidGain
from pinforce.monitoring.adaptation import GainSchedule

KP, KV = np.diag([200.0, 300.0]), np.diag([20.0, 20.0])


def _schedule(**kw: float) -> GainSchedule:
    args = dict(margin=50.0, Kp_max=1000.0, Kv_max=100.0, rate=0.0, keep_damping_ratio=True, dt=1e-3)
    args.update(kw)
    return GainSchedule(KP, KV, **args)  # type: ignore[arg-type]


def test_adds_what_keeps_the_margin_and_never_lowers_it() -> None:
    s = _schedule()
    assert s.update(math.nan) == (0.0, 1.0)  # no estimate, no change
    delta, scale = s.update(-100.0)
    assert delta == pytest.approx(150.0)  # m̲ + δ = 50
    assert scale == pytest.approx(math.sqrt(350.0 / 200.0))  # Kv ∝ √Kp keeps ζ
    assert s.update(200.0)[0] == pytest.approx(150.0)  # monotone


def test_rate_and_caps() -> None:
    s = _schedule(rate=10000.0)  # 10 N/m per step of 1 ms
    assert s.update(-100.0)[0] == pytest.approx(10.0)
    assert s.update(-100.0)[0] == pytest.approx(20.0)
    capped = _schedule(Kp_max=400.0, Kv_max=22.0)
    delta, scale = capped.update(-1000.0)
    assert delta == pytest.approx(100.0)  # λ_max(Kp + δI) = 400
    assert scale == pytest.approx(22.0 / 20.0)  # below √(300 / 200)


def test_command_is_law_8_with_the_added_gains() -> None:
    s = _schedule()
    delta, scale = s.update(0.0)
    J = np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.3]])
    e, e_dot = np.array([0.01, -0.02]), np.array([0.1, 0.05])
    expected = J.T @ (delta * e + (scale - 1.0) * KV @ e_dot)
    np.testing.assert_allclose(s.command(J, e, e_dot), expected)


def test_caps_below_the_gains_are_refused() -> None:
    with pytest.raises(InvalidGain, match="Kp_max"):
        _schedule(Kp_max=250.0)
    with pytest.raises(InvalidGain, match="Kv_max"):
        _schedule(Kv_max=10.0)


def test_at_its_cap_the_schedule_holds_the_largest_gains_it_can_reach() -> None:
    schedule = _schedule()
    capped = schedule.at_cap()
    assert capped.delta == pytest.approx(1000.0 - 300.0)  # Kp_max minus Kp's largest eigenvalue
    assert capped.scale == pytest.approx(min(math.sqrt((200.0 + 700.0) / 200.0), 100.0 / 20.0))
    assert capped.update(-1e9) == (capped.delta, capped.scale)  # held there
    assert schedule.delta == 0.0 and schedule.scale == 1.0  # the original untouched
