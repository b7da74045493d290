"""The passivity observer: the energies of its ports against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from pinforce.monitoring.passivity import PassivityObserver
from pinforce.robot.model import KinematicState
from pinforce.world.environments.circular_wall import CircularWall
from pinforce.world.environments.paper_model import PaperForceModel
from pinforce.world.trajectories.base import Reference

DT = 1e-4
J = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5]])  # (p, n), full row rank
G = np.array([1.0, -2.0, 0.5])


def _run(env, Kp: np.ndarray, Kv: np.ndarray, window: float = 0.0) -> tuple[PassivityObserver, list, list]:
    """A motion X(t), a moving Xd(t), and a PD command U = Jᵀ f_c + G: the observer's energies."""
    obs = PassivityObserver(env, DT, window)
    energies, errors = [], []
    for t in np.arange(0.0, 1.0, DT):
        X = np.array([0.72 + 0.02 * np.sin(3 * t), 0.01 * np.sin(5 * t)])
        Xdot = np.array([0.06 * np.cos(3 * t), 0.05 * np.cos(5 * t)])
        Xd, Xd_dot = np.array([0.72 + 0.01 * t, 0.0]), np.array([0.01, 0.0])
        e, e_dot = Xd - X, Xd_dot - Xdot
        U = (Kp @ e + Kv @ e_dot).dot(J) + G
        state = KinematicState(np.zeros(3), np.zeros(3), X, Xdot, J, G)
        energies.append(obs.update(state, Reference(Xd, Xd_dot, np.zeros(2)), U))
        errors.append(e)
    return obs, energies, errors


def test_pd_controller_port_absorbs_its_spring_energy_plus_dissipation() -> None:
    Kp, Kv = np.diag([300.0, 500.0]), np.diag([20.0, 30.0])
    _, energies, errors = _run(PaperForceModel(0.0, 0.0, 2), Kp, Kv)
    E_c = np.array([E[0] for E in energies])
    spring = np.array([0.5 * e @ Kp @ e for e in errors])
    assert np.all(E_c >= spring - spring[0] - 1e-4)  # ½ eᵀKp e + ∫ ėᵀKv ė ≥ ½ eᵀKp e
    assert E_c[-1] > 0.0


def test_model_7_is_a_source_and_the_loop_is_passive_exactly_when_10_holds() -> None:
    Kv = np.diag([20.0, 20.0])
    env = PaperForceModel(100.0, 50.0, 2)
    _, energies, errors = _run(env, np.diag([300.0, 300.0]), Kv)
    E_env = np.array([E[1] for E in energies])
    stored = np.array([0.5 * e @ env.stiffness @ e for e in errors])
    np.testing.assert_allclose(E_env, -(stored - stored[0]), atol=2e-4)  # −½ eᵀ(Ke + ΔKe)e
    assert min(E[2] for E in energies) > -1e-4  # K1 = 150 > 0: passive
    _, broken, _ = _run(env, np.diag([20.0, 20.0]), np.eye(2))  # K1 = −130 < 0, little damping
    assert min(E[2] for E in broken) < -1e-3


def test_a_wall_port_is_absolute_and_not_watched() -> None:
    wall = CircularWall([0.0, 0.0], 0.7, 100.0, 0.0, damping=0.0)
    obs, energies, _ = _run(wall, np.diag([300.0, 300.0]), np.diag([20.0, 20.0]))
    assert not obs.active_environment
    E_c, E_env, E_obs = energies[-1]
    assert E_obs == E_c
    t = 1.0 - DT
    X_end = np.array([[0.72 + 0.02 * np.sin(3 * t), 0.01 * np.sin(5 * t)]])
    depth, depth0 = wall.penetration(X_end)[0], 0.02
    assert E_env == pytest.approx(0.5 * 100.0 * (depth**2 - depth0**2), abs=2e-4)  # ½ k δ², stored


def test_window_forgets_old_energy() -> None:
    Kp, Kv = np.diag([300.0, 500.0]), np.diag([20.0, 30.0])
    env = PaperForceModel(0.0, 0.0, 2)
    _, summed, _ = _run(env, Kp, Kv)
    _, forgetting, _ = _run(env, Kp, Kv, window=0.05)
    assert abs(forgetting[-1][0]) < abs(summed[-1][0])


def test_every_step_observer_is_the_live_one_when_the_law_runs_every_step() -> None:
    from helpers import PAPER
    from pinforce.monitoring.passivity import observed_at_every_step
    from pinforce.scenario.build import build
    from pinforce.scenario.load import load_scenario
    from pinforce.scenario.run import run_simulation

    overrides = {
        "simulation.duration": 0.1,
        "simulation.control_period": 5e-4,
        "passivity.enabled": True,
        "environment.type": "paper-model",
    }
    setup = build(load_scenario(PAPER, overrides=overrides))
    result = run_simulation(setup)
    every = observed_at_every_step(result, setup.robot, setup.environment)
    np.testing.assert_allclose(every, result.terms["E_observed"], rtol=1e-9, atol=1e-12)
    assert "every_step_warning_time_s" in result.metadata["passivity"]
