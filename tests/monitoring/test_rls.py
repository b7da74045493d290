"""Least squares with forgetting: exact on noise-free data, honest standard errors, no wind-up."""

from __future__ import annotations

import numpy as np
import pytest

from pinforce.errors import PinforceError
from pinforce.monitoring.rls import ForgettingLeastSquares


def _fit(
    noise: float, samples: int = 2000, seed: int = 0, window: float = 0.5
) -> tuple[ForgettingLeastSquares, np.ndarray]:
    rng = np.random.default_rng(seed)
    theta = np.array([[300.0, -20.0], [5.0, 150.0]])  # (r, m)
    ls = ForgettingLeastSquares.with_window(2, 2, 1e-3, window)
    for _ in range(samples):
        phi = rng.normal(size=2) * [0.01, 0.1]
        ls.update(phi, phi.dot(theta) + noise * rng.standard_normal(2))
    return ls, theta


def test_recovers_the_parameters_exactly_without_noise() -> None:
    ls, theta = _fit(0.0, window=0.1)
    assert ls.solved
    np.testing.assert_allclose(ls.theta, theta, rtol=1e-9)
    # the a-priori residuals of the first samples (before any estimate) are forgotten
    assert np.all(ls.standard_errors() < 1e-6 * np.abs(theta).max())


def test_standard_errors_cover_the_error_under_noise() -> None:
    errors = []
    for seed in range(20):
        ls, theta = _fit(0.05, seed=seed)
        errors.append(np.abs(ls.theta - theta) / ls.standard_errors())
    z = np.array(errors)
    assert np.all(np.isfinite(z))
    assert 0.4 < np.sqrt(np.mean(z**2)) < 1.6  # the standard errors are of the right size
    assert np.mean(z < 3.0) > 0.95


def test_no_sample_no_estimate_and_no_wind_up() -> None:
    ls = ForgettingLeastSquares(2, 1, 0.99)
    assert not ls.solved and ls.information(2) == 0.0
    for _ in range(100):
        ls.update(np.zeros(2), np.zeros(1))
    assert not ls.solved  # φ = 0 teaches nothing
    assert np.all(np.isinf(ls.standard_errors()))
    assert np.all(np.isfinite(ls.R))


def test_a_sample_that_would_erase_the_excitation_is_skipped() -> None:
    ls = ForgettingLeastSquares(1, 1, 0.9)
    for _ in range(50):
        assert ls.update(np.array([1.0]), np.array([2.0]), 1, 0.5)
    added = [ls.update(np.array([0.0]), np.array([0.0]), 1, 0.5) for _ in range(50)]
    assert added[0] and not added[-1]  # poor samples are taken until the next would cross the floor
    assert ls.information(1) >= 0.5 and ls.theta[0, 0] == pytest.approx(2.0)
    assert ls.update(np.array([0.0]), np.array([0.0]))  # without a floor it forgets
    assert ls.information(1) < 0.5


def test_forgetting_factor_is_checked() -> None:
    with pytest.raises(PinforceError, match="forgetting"):
        ForgettingLeastSquares(1, 1, 1.5)
