"""The monitor on a run built to break condition (10) halfway (a stiffness step at t = 0.5 s):
it warns before the divergence; the adaptive option keeps the run stable with a positive margin."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from helpers import ROOT
from pinforce.errors import ScenarioError, UnstableStep
from pinforce.scenario.build import build
from pinforce.scenario.load import load_scenario
from pinforce.scenario.run import format_summary, run_simulation
from pinforce.simulation.metrics import run_metrics

STEP = ROOT / "examples" / "monitor" / "monitor_step.toml"
FAST = {"simulation.dt": 1e-3, "simulation.control_period": 1e-3}


def _run(**overrides: Any):
    setup = build(load_scenario(STEP, overrides={**FAST, **overrides}))
    result = run_simulation(setup)
    return setup, result, run_metrics(result, setup)


@pytest.fixture(scope="module")
def fixed() -> tuple[Any, Any, dict[str, Any]]:
    return _run()


def test_the_step_breaks_10_and_the_run_diverges(fixed) -> None:
    setup, result, metrics = fixed
    assert setup.preconditions[0].holds  # (10) holds at build time, before the step
    assert metrics["diverged"] and metrics["divergence_time_s"] > 0.6
    after = result.t >= 0.51
    assert np.all(result.terms["margin_true"][after] == pytest.approx(-100.0))


def test_the_warning_comes_after_the_step_and_before_the_divergence(fixed) -> None:
    _, result, metrics = fixed
    mon = result.metadata["monitor"]
    assert 0.5 <= mon["warning_time_s"] < 0.55
    assert mon["warning_time_s"] <= mon["margin_zero_time_s"] < metrics["divergence_time_s"]
    assert metrics["monitor_warning_time_s"] == mon["warning_time_s"]
    assert "warning: condition (10) with the estimated stiffness" in format_summary(result)


def test_the_estimate_converges_to_the_stepped_stiffness(fixed) -> None:
    _, result, _ = fixed
    k = np.searchsorted(result.t, 0.45)
    np.testing.assert_allclose(result.terms["Ke_hat"][k], [150.0, 150.0], rtol=1e-3)
    end = np.searchsorted(result.t, 0.95)
    np.testing.assert_allclose(result.terms["Ke_hat"][end], [400.0, 400.0], rtol=0.01)
    assert math.isnan(result.terms["margin_hat"][0])  # at rest on the reference: no estimate


def test_the_adaptive_option_keeps_the_run_stable_with_a_positive_margin() -> None:
    _, result, metrics = _run(**{"adaptation.enabled": True})
    assert not metrics["diverged"] and metrics["max_error_m"] < 0.1
    low = result.terms["margin_low"]
    assert np.all(low[np.isfinite(low)] > 0.0)
    assert result.terms["margin_true"][-1] > 0.0
    delta = result.terms["Kp_added"]
    # 250 N/m would do; the schedule keeps the peak of the bound in the estimator's transient
    assert np.all(np.diff(delta) >= 0.0) and 250.0 <= delta[-1] <= 600.0
    assert metrics["Kp_added_n_per_m"] == delta[-1]


def test_pd_declares_10_and_is_monitored_too() -> None:
    setup, result, _ = _run(**{"controller.type": "pd", "simulation.duration": 0.7})
    assert setup.controller.label.startswith("PD control") and "monitored" in setup.controller.label
    assert 0.5 <= result.metadata["monitor"]["warning_time_s"] < 0.55


def test_load_and_build_refuse_what_cannot_be_monitored() -> None:
    with pytest.raises(ScenarioError, match="set simulation"):
        load_scenario(STEP, overrides={"simulation.control_period": 0.0})
    with pytest.raises(ScenarioError, match="set monitor"):
        load_scenario(STEP, overrides={"monitor.enabled": False, "adaptation.enabled": True})
    with pytest.raises(ScenarioError, match="unknown estimator type 'kalman'"):
        load_scenario(STEP, overrides={"monitor.estimator": "kalman"})
    with pytest.raises(ScenarioError, match="window must be"):
        load_scenario(STEP, overrides={"monitor.window": 0.0})
    scenario = load_scenario(STEP, overrides={**FAST, "controller.type": "impedance"})
    with pytest.raises(ScenarioError, match="does not declare it"):
        build(scenario)


def test_the_force_sensor_reads_the_true_force_late_and_noisy() -> None:
    from pinforce.monitoring.monitor import ForceSensor
    from pinforce.robot.model import KinematicState
    from pinforce.world.environments.paper_model import PaperForceModel
    from pinforce.world.trajectories.base import Reference

    env = PaperForceModel(100.0, 0.0, 2)
    ref = Reference(np.zeros(2), np.zeros(2), np.zeros(2))
    sensor = ForceSensor(env, 0.0, 0, delay=2)
    readings = []
    for k in range(5):
        X = np.array([0.01 * k, 0.0])
        sensor.measure(
            KinematicState(np.zeros(3), np.zeros(3), X, np.zeros(2), np.zeros((2, 3)), np.zeros(3)), ref
        )
        readings.append(sensor.F[0])
    np.testing.assert_allclose(readings, [0.0, 0.0, 0.0, -1.0, -2.0])  # two periods late
    noisy = ForceSensor(env, 0.5, 1, delay=0)
    state = KinematicState(np.zeros(3), np.zeros(3), np.zeros(2), np.zeros(2), np.zeros((2, 3)), np.zeros(3))
    samples = []
    for _ in range(2000):
        noisy.measure(state, ref)
        samples.append(noisy.F)
    assert np.std(samples) == pytest.approx(0.5, rel=0.05)


def test_caps_the_sampled_loop_cannot_hold_are_refused_before_the_run() -> None:
    """With the paper's Kv = 350, the default Kv_max = 1000 N·s/m is beyond what a 2 kHz hold holds
    on planar3's wrist; a cap of 500 is not."""
    overrides = {"environment.type": "wall", "controller.Kv": 350.0, "adaptation.enabled": True}
    with pytest.raises(UnstableStep, match=r"at the gains \[adaptation\] may reach .*Kv_max = 1000"):
        build(load_scenario(STEP, overrides=overrides))
    build(load_scenario(STEP, overrides={**overrides, "adaptation.Kv_max": 500.0}))
