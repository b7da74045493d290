"""The estimators recover a known stiffness and damping from synthetic measurements, with and
without noise, and give no estimate without excitation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinforce.errors import ScenarioError
from pinforce.monitoring.estimators import (
    ESTIMATORS,
    MatrixStiffness,
    NormalStiffness,
    StiffnessEstimate,
    choose,
)
from pinforce.robot.model import KinematicState
from pinforce.world.environments.circular_wall import CircularWall
from pinforce.world.environments.paper_model import PaperForceModel
from pinforce.world.trajectories.base import Reference

DT = 1e-3
ZERO = np.zeros(2)


def _state(X: np.ndarray, Xdot: np.ndarray) -> KinematicState:
    return KinematicState(np.zeros(3), np.zeros(3), X, Xdot, np.zeros((2, 3)), np.zeros(3))


def _wall(k: float = 900.0, b: float = 5.0) -> CircularWall:
    return CircularWall([0.0, 0.0], 0.7, 100.0, k - 100.0, damping=b)


def _press(est: NormalStiffness, wall: CircularWall, depths: np.ndarray, noise: float, seed: int = 0):
    """Push radially along x to each depth in turn; F is the wall's plus noise [N]."""
    rng = np.random.default_rng(seed)
    rate = np.gradient(depths, DT)
    ref = Reference(ZERO, ZERO, ZERO)
    out = []
    for d, v in zip(depths, rate, strict=True):
        X, Xdot = np.array([0.7 + d, 0.0]), np.array([v, 0.0])
        F = wall.compute_force(X, Xdot, ref) + noise * rng.standard_normal(2)
        out.append(est.update(_state(X, Xdot), ref, F))
    return out


def _oscillation(seconds: float = 0.6) -> np.ndarray:
    t = np.arange(round(seconds / DT)) * DT
    return 0.02 + 0.01 * np.sin(2 * np.pi * 3.0 * t)  # [m], always in contact


def test_wall_stiffness_and_damping_without_noise() -> None:
    wall = _wall()
    est = NormalStiffness(wall, DT, window=0.1, min_excitation=1e-3)
    estimate = _press(est, wall, _oscillation(), 0.0)[-1]
    k, _, k_true, b, _, excitation = est.values()
    assert k == pytest.approx(900.0, rel=1e-3) and k_true == 900.0
    assert b == pytest.approx(5.0, rel=0.05)
    assert excitation > 0.01
    assert estimate is not None and estimate.K[0, 0] == pytest.approx(900.0, rel=1e-3)
    assert estimate.K[1, 1] == pytest.approx(100.0)  # across the normal: the nominal Ke


def test_wall_stiffness_and_damping_with_noise_within_their_bands() -> None:
    wall = _wall()
    est = NormalStiffness(wall, DT, window=0.2, min_excitation=1e-3)
    _press(est, wall, _oscillation(), 0.5)
    k, k_sd, _, b, b_sd, _ = est.values()
    assert 0.0 < k_sd < 20.0 and abs(k - 900.0) < 4.0 * k_sd
    assert 0.0 < b_sd and abs(b - 5.0) < 4.0 * b_sd


def test_no_estimate_before_contact_nor_while_nothing_moves() -> None:
    wall = _wall()
    est = NormalStiffness(wall, DT, window=0.1, min_excitation=1e-3)
    free = _press(est, wall, np.full(200, -0.01), 0.0)  # outside the wall
    assert all(e is None for e in free)
    assert math.isnan(est.values()[0])
    grazing = _press(est, wall, np.full(200, 1e-4), 0.0)  # in contact, too little penetration
    assert all(e is None for e in grazing)
    assert est.values()[5] == pytest.approx(1e-4)


def test_model_7_matrix_with_and_without_noise() -> None:
    K = np.array([[150.0, 30.0], [30.0, 250.0]])
    env = PaperForceModel(100.0, K - 100.0 * np.eye(2), 2)
    t = np.arange(600) * DT
    for noise, tolerance in ((0.0, 1e-6), (0.2, 0.05)):
        rng = np.random.default_rng(1)
        est = MatrixStiffness(env, DT, window=0.2, min_excitation=1e-3)
        for tk in t:
            X = np.array([0.01 * np.sin(5 * tk), 0.01 * np.cos(7 * tk)])
            ref = Reference(ZERO, ZERO, ZERO)
            F = env.compute_force(X, ZERO, ref) + noise * rng.standard_normal(2)
            estimate = est.update(_state(X, ZERO), ref, F)
        assert isinstance(estimate, StiffnessEstimate)
        np.testing.assert_allclose(estimate.K, K, rtol=tolerance)
        hat, sd, true, _ = est.values()
        np.testing.assert_array_equal(true, np.diag(K))
        assert np.all(np.abs(hat - true) <= 4.0 * sd + 1e-6)


def test_model_7_no_estimate_at_rest_on_the_reference_or_along_one_direction() -> None:
    env = PaperForceModel(100.0, 50.0, 2)
    est = MatrixStiffness(env, DT, window=0.1, min_excitation=1e-3)
    ref = Reference(ZERO, ZERO, ZERO)
    for k in range(300):
        X = np.array([0.0 if k < 100 else 0.01 * np.sin(0.05 * k), 0.0])  # x only: y unexcited
        assert est.update(_state(X, ZERO), ref, env.compute_force(X, ZERO, ref)) is None


def test_auto_picks_by_the_environment_and_names_are_checked() -> None:
    assert choose("auto", _wall(), []) is NormalStiffness
    assert choose("auto", PaperForceModel(100.0, 0.0, 2), []) is MatrixStiffness
    assert choose("matrix", _wall(), []) is MatrixStiffness
    assert ESTIMATORS.names() == ["matrix", "normal"]
    with pytest.raises(ScenarioError, match="unknown estimator type 'kalman'"):
        choose("kalman", _wall(), [])
