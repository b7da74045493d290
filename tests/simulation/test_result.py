"""The recorded result: its figures, its files (trajectory.npz, summary.json) read back, and JSON values."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PAPER
from pinforce.simulation.result import ARRAYS, METADATA, jsonable

Q0 = np.array([0.8284, -1.1076, -0.6312])  # near the paper's start posture


def _assert_same(loaded: pinforce.Result, result: pinforce.Result) -> None:
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(loaded, name), getattr(result, name), err_msg=name)
    assert list(loaded.terms) == list(result.terms)
    for name, values in result.terms.items():
        np.testing.assert_array_equal(loaded.terms[name], values, err_msg=name)
    if result.V is None:
        assert loaded.V is None
    else:
        np.testing.assert_array_equal(loaded.V, result.V)
    assert (loaded.dt, loaded.integrator, loaded.status, loaded.message) == (
        result.dt,
        result.integrator,
        result.status,
        result.message,
    )
    assert loaded.wall_time_s == result.wall_time_s


@pytest.mark.parametrize(("kind", "has_v"), [("robust", True), ("impedance", False)])
def test_a_run_reads_back_what_it_saved(tmp_path: Path, kind: str, has_v: bool) -> None:
    """Law (8) records V beside its terms; impedance control has no Lyapunov function, so no V."""
    scenario = pinforce.load_scenario(PAPER, overrides={"controller.type": kind, "simulation.duration": 0.1})
    result = pinforce.run_simulation(pinforce.build(scenario))
    assert (result.V is not None) == has_v
    result.save(tmp_path)
    with np.load(tmp_path / "trajectory.npz") as npz:
        assert set(npz.files) == set(result.arrays())
        assert ("V" in npz.files) == has_v
    loaded = pinforce.Result.load(tmp_path)
    _assert_same(loaded, result)
    assert loaded.metadata == {k: jsonable(result.metadata[k]) for k in METADATA if k in result.metadata}
    assert [t["name"] for t in loaded.metadata["terms"]] == list(result.terms)


def test_a_bare_simulation_reads_back_its_terms_and_v(robot, paper_gains, tmp_path: Path) -> None:
    """A Result from simulate() itself (no metadata) keeps its terms and V through save and load."""
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    law = pinforce.RobustTrackingController(paper_gains)
    loop = pinforce.ClosedLoop(robot, law, env, pinforce.CircleArc())
    result = pinforce.simulate(loop, Q0, duration=0.05, dt=5e-4, lyapunov=law.lyapunov(env))
    assert list(result.terms) == ["U_pd", "U_robust", "sigma"] and result.V is not None
    result.save(tmp_path)
    loaded = pinforce.Result.load(tmp_path)
    assert list(loaded.terms) == list(result.terms), (
        "Result.load drops the terms that Result.save wrote into trajectory.npz when the metadata "
        "has no 'terms' list"
    )
    _assert_same(loaded, result)


def test_a_result_without_v_and_without_terms(tmp_path: Path) -> None:
    three, two = np.ones((3, 3)), np.ones((3, 2))
    res = pinforce.Result(
        np.array([0.0, 1e-3, 2e-3]), three, three, two, two, two, two, three, two, 1e-3, "euler"
    )
    assert res.V is None and res.terms == {} and set(res.arrays()) == set(ARRAYS)
    res.save(tmp_path)
    loaded = pinforce.Result.load(tmp_path)
    assert loaded.terms == {} and loaded.metadata == {}
    _assert_same(loaded, res)


def test_figures_of_a_result() -> None:
    t = np.array([0.0, 0.5, 1.0])
    X = np.array([[0.0, 0.0], [0.3, 0.4], [1.0, 0.0]])
    Xd = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    F = np.array([[3.0, 4.0], [0.0, 0.0], [0.0, 1.0]])
    U = np.array([[1.0, -2.0, 0.5], [0.0, 0.0, 0.0], [-3.0, 1.0, 0.0]])
    zeros = np.zeros((3, 2))
    res = pinforce.Result(t, np.zeros((3, 3)), np.zeros((3, 3)), X, zeros, Xd, zeros, U, F, 0.5, "rk4")
    np.testing.assert_allclose(res.error, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(res.force_magnitude, [5.0, 0.0, 1.0])
    s = res.summary()
    assert res.steps == 2 and s["steps"] == 2 and s["duration_s"] == 1.0
    assert s["rms_error_m"] == pytest.approx(math.sqrt(1.25 / 3)) and s["max_error_m"] == 1.0
    assert s["final_error_m"] == 1.0 and s["final_force_n"] == 1.0 and s["max_force_n"] == 5.0
    assert s["max_abs_torque_nm"] == 3.0 and s["max_abs_torque_per_joint_nm"] == [3.0, 2.0, 0.5]
    assert s["real_time_factor"] == math.inf  # wall time 0


def test_jsonable_gives_strict_json() -> None:
    value = {
        "array": np.arange(3.0),
        "matrix": np.eye(2),
        "float": np.float64(1.5),
        "int": np.int64(7),
        "bool": np.bool_(True),
        "nan": float("nan"),
        "inf": np.float64(np.inf),
        "nested": ({"x": np.float32(0.25)}, [np.nan, 2]),
        "text": "law (8)",
        "none": None,
    }
    out = jsonable(value)
    assert out == {
        "array": [0.0, 1.0, 2.0],
        "matrix": [[1.0, 0.0], [0.0, 1.0]],
        "float": 1.5,
        "int": 7,
        "bool": True,
        "nan": None,
        "inf": None,
        "nested": [{"x": 0.25}, [None, 2]],
        "text": "law (8)",
        "none": None,
    }
    assert type(out["int"]) is int and type(out["bool"]) is bool and type(out["float"]) is float
    json.dumps(out, allow_nan=False)  # no NaN or Infinity tokens


def test_a_diverged_runs_summary_is_valid_json(tmp_path: Path) -> None:
    scenario = pinforce.load_scenario(PAPER, overrides={"simulation.dt": 4e-3, "simulation.duration": 1.0})
    result = pinforce.run_simulation(pinforce.build(scenario, allow_unstable=True))
    assert result.status == "diverged"
    result.save(tmp_path)
    text = (tmp_path / "summary.json").read_text()
    summary = json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in summary.json"))
    assert summary["status"] == "diverged" and "diverged at t = " in summary["message"]
