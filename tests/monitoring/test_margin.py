"""The margin of (10) with the estimate, its lower bound, and the true margin."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinforce.monitoring.estimators import StiffnessEstimate
from pinforce.monitoring.margin import margin_of


def test_margins_against_a_direct_computation() -> None:
    Kp = np.diag([300.0, 500.0])
    K_hat = np.array([[180.0, 40.0], [40.0, 120.0]])
    m = margin_of(Kp, StiffnessEstimate(K_hat, 5.0), np.diag([120.0, 150.0]), 3.0)
    assert m.estimated == pytest.approx(float(np.linalg.eigvalsh(Kp - K_hat).min()))
    assert m.lower == pytest.approx(m.estimated - 15.0)
    assert m.true == pytest.approx(180.0)


def test_lower_bound_holds_for_every_matrix_within_the_error() -> None:
    rng = np.random.default_rng(3)
    Kp, K_hat = np.diag([300.0, 300.0]), np.diag([250.0, 200.0])
    m = margin_of(Kp, StiffnessEstimate(K_hat, 10.0), K_hat, 1.0)
    for _ in range(200):
        E = rng.normal(size=(2, 2))
        E = 0.5 * (E + E.T)
        E *= 10.0 / np.linalg.norm(E)  # Frobenius norm 10 = one standard error
        assert float(np.linalg.eigvalsh(Kp - K_hat - E).min()) >= m.lower - 1e-9


def test_no_estimate_no_margin() -> None:
    m = margin_of(np.eye(2) * 300.0, None, np.eye(2) * 150.0, 3.0)
    assert math.isnan(m.estimated) and math.isnan(m.lower) and m.true == pytest.approx(150.0)
