"""The figures of merit of a run, each against a direct computation from the recorded arrays."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pinforce
from helpers import ROOT
from pinforce.scenario.run import run_simulation
from pinforce.simulation.metrics import METRICS, force_target, run_metrics


def _run(scenario_file, changes: dict) -> tuple[pinforce.Setup, pinforce.Result]:
    base = {"simulation": {"duration": 0.2, **changes.pop("simulation", {})}}
    setup = pinforce.build(pinforce.load_scenario(scenario_file({**base, **changes})))
    return setup, run_simulation(setup)


def test_tracking_force_and_torque_figures(scenario_file) -> None:
    setup, res = _run(scenario_file, {})
    m = run_metrics(res, setup)
    assert list(m) == list(METRICS)
    err = np.linalg.norm(res.Xd - res.X, axis=1)
    assert m["rms_error_m"] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-12)
    assert m["max_error_m"] == pytest.approx(err.max()) and m["final_error_m"] == pytest.approx(err[-1])
    force = np.linalg.norm(res.F, axis=1)
    assert m["force_target_n"] == pytest.approx(100.0 * 0.05)  # nᵀKe n × depth, Ke = 100 N/m, 5 cm
    assert m["max_force_error_n"] == pytest.approx(np.abs(force - 5.0).max())
    assert m["final_force_error_n"] == pytest.approx(force[-1] - 5.0)
    assert m["peak_torque_nm"] == pytest.approx(np.abs(res.U).max())
    T = res.t[-1] - res.t[0]
    assert m["chattering_nm_per_s"] == pytest.approx(np.abs(np.diff(res.U, axis=0)).sum() / T)
    assert m["time_saturated"] == 0.0 and m["joint_limit_excess_rad"] == 0.0
    assert not m["diverged"] and math.isnan(m["divergence_time_s"])
    assert m["condition_10_holds"] and m["condition_10_margin"] == pytest.approx(180.0)


def test_a_torque_limit_is_timed(scenario_file) -> None:
    setup, res = _run(scenario_file, {"uncertainty": {"torque_limit": 15.0}})
    share = run_metrics(res, setup)["time_saturated"]
    direct = np.mean((np.abs(res.U) >= 15.0 * (1 - 1e-9)).any(axis=1))
    print(f"saturated {100 * share:.1f} % of the time at 15 N·m")
    assert 0.0 < share == pytest.approx(direct)


def test_divergence_is_the_first_sample_beyond_the_error_bound(scenario_file) -> None:
    setup, res = _run(scenario_file, {})
    err = np.linalg.norm(res.Xd - res.X, axis=1)
    bound = float(np.quantile(err, 0.5))
    m = run_metrics(res, setup, divergence_error_m=bound)
    assert m["diverged"] and m["divergence_time_s"] == pytest.approx(res.t[np.argmax(err > bound)])


def test_force_targets_away_from_a_wall_on_a_table_and_for_force_control(scenario_file) -> None:
    setup, res = _run(scenario_file, {"environment": {"type": "paper-model"}})
    assert np.isnan(force_target(res, setup)).all() and math.isnan(run_metrics(res, setup)["force_target_n"])
    setup, res = _run(scenario_file, {"controller": {"type": "force-position"}})
    np.testing.assert_allclose(force_target(res, setup), 5.0)  # the setpoint
    table = pinforce.build(pinforce.load_scenario(ROOT / "examples" / "scenarios" / "ur5_table.toml"))
    np.testing.assert_allclose(force_target(res, table), 1000.0 * 0.006)  # nᵀKe n × depth of the table


@pytest.mark.parametrize(
    ("changes", "condition_10", "preconditions_hold"),
    [
        ({}, (True, 180.0), True),  # law (8): condition (10), Kp − Ke − ΔKe = diag(180, 350)
        ({"controller": {"type": "pd"}}, (True, 180.0), True),
        ({"controller": {"type": "impedance"}}, (None, None), None),  # a wall is passive: nothing to hold
        ({"controller": {"type": "impedance"}, "environment": {"type": "paper-model"}}, (None, None), True),
        ({"controller": {"type": "sliding-mode"}}, (None, None), None),
    ],
)
def test_preconditions_are_the_laws_own(
    scenario_file, changes: dict, condition_10, preconditions_hold
) -> None:
    setup, res = _run(scenario_file, changes)
    m = run_metrics(res, setup)
    assert (m["condition_10_holds"], m["condition_10_margin"]) == condition_10
    assert m["preconditions_hold"] is preconditions_hold


def test_a_broken_precondition_is_reported(scenario_file) -> None:
    changes = {"environment": {"delta_Ke": [250.0, 50.0]}, "simulation": {"allow_unstable": True}}
    setup, res = _run(scenario_file, changes)
    m = run_metrics(res, setup)
    assert m["condition_10_holds"] is False and m["condition_10_margin"] == pytest.approx(-50.0)
    assert m["preconditions_hold"] is False


def test_a_pose_task_adds_its_orientation_error_and_a_position_task_leaves_it_empty(scenario_file) -> None:
    setup, res = _run(scenario_file, {})
    m = run_metrics(res, setup)
    assert m["rms_orientation_error_rad"] is None and m["max_orientation_error_rad"] is None
    path = ROOT / "examples" / "scenarios" / "ur5_table_pose.toml"
    pose = pinforce.build(pinforce.load_scenario(path, overrides={"simulation.duration": 0.3}))
    res = run_simulation(pose)
    m = run_metrics(res, pose)
    assert res.orientation_error is not None
    angle = np.linalg.norm(res.orientation_error, axis=1)
    assert angle.max() > 0.0
    assert m["rms_orientation_error_rad"] == pytest.approx(np.sqrt(np.mean(angle**2)), rel=1e-12)
    assert m["max_orientation_error_rad"] == pytest.approx(angle.max(), rel=1e-12)
