"""The benchmark, benchmarks/bench_step.py, runs in its quick mode and writes its table and JSON;
no timing is asserted. It is a script beside the package (``pinforce bench`` is gone)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

import pinforce
from helpers import ROOT, benchmarks_importable

SCRIPT = ROOT / "benchmarks" / "bench_step.py"
PLANAR3_KEYS = (
    "aba_us",
    "euler_step_us",
    "rk4_step_us",
    "euler_ratio",
    "python_euler_ratio",
    "python_euler_ratio_panda",
    "rk4_ratio_per_eval",
    "paper_scenario_wall_s",
    "real_time_factor",
    "sweep_runs_per_s_1proc",
    "sweep_runs_per_s_2proc",
    "sweep_speedup_2proc",
    "compiled_eval_ratio",
    "mc_runs_per_s_1proc",
    "mc_runs_per_s_2proc",
    "mc_python_runs_per_s_2proc",
    "compile_first_use_s",
    "inlined_ratio",
    "run_wall_s",
    "run_cpu_s",
)


@pytest.fixture(scope="module")
def bench() -> ModuleType:
    """The script as a module (benchmarks/ on sys.path meanwhile)."""
    with benchmarks_importable():
        import bench_step
    return bench_step


@pytest.fixture(scope="module")
def inlined(bench: ModuleType) -> ModuleType:
    """benchmarks/bench_inlined.py, which bench_step imports."""
    return sys.modules["bench_inlined"]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[subprocess.CompletedProcess[str], Path]:
    """``python benchmarks/bench_step.py --quick --json FILE``, as the docs say, from another folder."""
    folder = tmp_path_factory.mktemp("bench")
    out = folder / "bench.json"
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        cwd=folder,
        timeout=300,
        env=dict(os.environ, PINFORCE_CACHE_DIR=str(folder / "cache")),
    )
    return done, out


def _finished(quick_run: tuple[subprocess.CompletedProcess[str], Path]) -> tuple[str, dict]:
    """The benchmark's printed table and its JSON, once it has exited 0."""
    done, out = quick_run
    assert done.returncode == 0, done.stderr
    assert f"results in {out}" in done.stdout
    return done.stdout, json.loads(out.read_text())


def test_quick_benchmark_prints_the_table(quick_run) -> None:
    table, _ = _finished(quick_run)
    print(table)
    assert "euler/aba" in table and "rk4/4/aba" in table
    assert "planar3" in table and "real time" in table and "runs/s" in table and "compiled" in table
    assert "mj rk4/pf rk4" in table


def test_quick_benchmark_writes_the_json_keys(quick_run) -> None:
    _, results = _finished(quick_run)
    for key in PLANAR3_KEYS:
        assert results[key] > 0.0, key
    assert results["euler_ratio"] == pytest.approx(results["euler_step_us"] / results["aba_us"])
    assert results["rk4_ratio_per_eval"] == pytest.approx(results["rk4_step_us"] / 4 / results["aba_us"])
    assert results["sweep_speedup_2proc"] == pytest.approx(
        results["sweep_runs_per_s_2proc"] / results["sweep_runs_per_s_1proc"]
    )
    assert 0.0 <= results["compiled_vs_python_max_dx_m"] <= 1e-9
    assert results["quick"] is True
    assert {"cpu", "cpu_count", "python", "pinocchio"} <= set(results["machine"])
    assert results["robots"]["planar3"]["n"] == 3
    assert set(results["first_compile_s"]) == {"3"}  # (f): the quick mode's one chain
    assert results["run_repeats"] == len(results["run_wall_samples_s"]) == 1  # (g): one run after a warm-up
    assert results["first_compile_s"]["3"] > results["compile_cache_hit_s"]["3"] > 0.0
    assert results["chain_eval_ratio"]["3"] > 0.0 and results["compile_flags"]["3"].startswith("-O")
    for name, row in results["robots"].items():
        assert row["euler_step_us"] > 0.0 and row["rk4_step_us"] > 0.0 and row["compiled_eval_us"] > 0.0, name
    for name in ("planar3", "ur5", "panda"):  # (g): bench_plants.py
        row = results["plants"][name]
        assert row["mj_rk4_step_us"] > 0.0 and row["pinforce_rk4_step_us"] > 0.0, name
        assert row["mj_rk4_per_pinforce_rk4"] == pytest.approx(
            row["mj_rk4_step_us"] / row["pinforce_rk4_step_us"]
        )


def test_a_sweep_run_of_the_benchmark_is_as_short_as_asked(
    bench: ModuleType, monkeypatch: pytest.MonkeyPatch
) -> None:
    """One sweep run, in this process: the scenario from its file, simulated for the quick duration."""
    durations = []
    run_simulation = pinforce.run_simulation

    def recorded(setup: pinforce.Setup, **kwargs: object) -> pinforce.Result:
        result = run_simulation(setup, **kwargs)
        durations.append(result.summary()["duration_s"])
        return result

    monkeypatch.setattr(pinforce, "run_simulation", recorded)
    quick = bench.Settings.quick()
    assert bench._sweep_run((str(bench.PAPER_SCENARIO), quick.sweep_duration)) > 0.0
    assert durations == [pytest.approx(quick.sweep_duration)]


def test_the_script_says_its_flags() -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True, text=True, check=True)
    assert "--json" in done.stdout and "--quick" in done.stdout


@pytest.mark.parametrize("arm", ["planar3", "ur5"])
def test_the_inlined_loop_is_simulate_bit_for_bit(bench: ModuleType, inlined: ModuleType, arm: str) -> None:
    """The floor the benchmark measures does the same work: the same samples, V and terms, to the bit;
    on planar3's strided rows ("xz") and circular wall, and on the UR5's three rows under model (7)."""
    if arm == "planar3":
        setup = pinforce.build(pinforce.load_scenario(bench.PAPER_SCENARIO))
        loop, q0, lyapunov = setup.loop, setup.q0, setup.lyapunov
    else:
        case = bench.arm_loop(arm)
        if case is None:
            pytest.skip("example_robot_data has no UR5")
        loop, q0, lyapunov = case
    run = inlined.inlined_run(loop, q0, lyapunov, 5e-4, 0.05)
    reference = pinforce.simulate(loop, q0, duration=0.05, dt=5e-4, integrator="euler", lyapunov=lyapunov)
    inlined.check_same(run, reference)
    assert run.steps == 100 and np.count_nonzero(run.F) > 0
    reference.U[50, 0] += 1e-12
    with pytest.raises(AssertionError, match="U differs"):
        inlined.check_same(run, reference)


def test_the_inlined_loop_is_law_8_on_a_position_task_only(bench: ModuleType, inlined: ModuleType) -> None:
    setup = pinforce.build(pinforce.load_scenario(bench.PAPER_SCENARIO, overrides={"controller.type": "pd"}))
    with pytest.raises(ValueError, match="law \\(8\\) on a position task"):
        inlined.inlined_run(setup.loop, setup.q0, setup.lyapunov, 5e-4, 0.01)
