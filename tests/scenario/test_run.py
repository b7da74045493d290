"""A run from a built scenario: its summary names the law actually run, its terms and its preconditions;
the contract files and the figures are written."""

from __future__ import annotations

import io
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pinforce
from helpers import PAPER, PAPER_CONDITION_10, ROOT
from pinforce.scenario.figures import figure_worker_for
from pinforce.scenario.run import FIGURES, describe, progress_bar
from pinforce.simulation.result import jsonable
from pinforce.viewing import plots
from pinforce.viewing.worker import FigureWorker, cpus


@pytest.fixture(scope="module")
def runs() -> dict[str, tuple[pinforce.Setup, pinforce.Result]]:
    out = {}
    for kind in ("robust", "impedance"):
        scenario = pinforce.load_scenario(
            PAPER, overrides={"controller.type": kind, "simulation.duration": 0.2}
        )
        setup = pinforce.build(scenario)
        out[kind] = (setup, pinforce.run_simulation(setup))
    return out


def test_an_impedance_runs_summary_names_impedance_control(runs) -> None:
    setup, result = runs["impedance"]
    s = json.loads(json.dumps(jsonable(result.summary())))
    assert s["controller"] == "impedance" and s["controller_title"] == "impedance control"
    assert [t["name"] for t in s["terms"]] == ["U_task", "H"]
    assert s["terms"][0] == {
        "name": "U_task",
        "unit": "N·m",
        "doc": setup.controller.terms[0].doc,
        "size": "n",
    }
    assert "condition_10" not in s and s["preconditions"] == {}  # a wall is passive: nothing to hold
    assert "K1" not in s  # no Lyapunov function
    assert set(result.terms) == {"U_task", "H"} and result.V is None


def test_a_law_8_runs_summary_has_condition_10_and_its_terms(runs) -> None:
    _setup, result = runs["robust"]
    s = result.summary()
    assert s["controller"] == "robust" and s["controller_title"] == "law (8)"
    assert [t["name"] for t in s["terms"]] == ["U_pd", "U_robust", "sigma"]
    assert [t["size"] for t in s["terms"]] == ["n", "n", "1"]
    assert s["condition_10"] == PAPER_CONDITION_10
    assert s["preconditions"] == {"condition_10": s["condition_10"]}
    assert s["K1"] == [[180.0, 0.0], [0.0, 350.0]]
    assert result.V is not None and set(result.terms) == {"U_pd", "U_robust", "sigma"}


def test_the_summary_describes_the_set_up(runs) -> None:
    setup, result = runs["robust"]
    s = result.summary()
    assert s["scenario"] == "paper" and s["scenario_file"] == "paper.toml"
    assert s["overrides"] == {"controller.type": "robust", "simulation.duration": 0.2}
    assert s["environment"] == "wall" and s["environment_title"] == "circular wall"
    assert s["environment_params"] == setup.environment.to_params()
    assert s["environment_params"]["radius"] == 0.76 and s["environment_params"]["depth"] == 0.05
    assert s["Ke"] == [[100.0, 0.0], [0.0, 100.0]] and s["delta_Ke"] == [[20.0, 0.0], [0.0, 50.0]]
    assert len(s["surface"]["vertices"]) > 10 and s["trajectory"] == "circle"
    assert s["urdf"] == str(ROOT / "robots" / "planar3" / "planar3.urdf")
    assert (s["end_effector"], s["task_axes"], s["dof"]) == ("tip", "xz", 3)
    np.testing.assert_array_equal(s["q0_rad"], setup.q0)
    assert s["nullspace_posture_term"] is False and "wall" not in s["environment_params"]
    assert not {"plane", "condition"} & set(s)  # the old keys are gone
    for key, value in pinforce.joint_drift(setup.robot, result).items():
        assert s[key] == value
    assert s["joint_limit_excess_rad"] == 0.0 and s["joint_limit_exceeded"] is None


def test_an_environment_without_a_surface_has_none() -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, environment="paper-model"))
    described = describe(setup, setup.loop.trajectory.sample(0.0).Xd[None])
    assert described["surface"] is None and described["environment_params"] == {
        "Ke": [[100.0, 0.0], [0.0, 100.0]],
        "delta_Ke": [[20.0, 0.0], [0.0, 50.0]],
    }


def test_format_summary_names_the_law_actually_run(runs) -> None:
    robust = pinforce.format_summary(runs["robust"][1])
    impedance = pinforce.format_summary(runs["impedance"][1])
    print(robust, impedance, sep="\n")
    assert robust.startswith(
        "paper: law (8) on planar3 against circular wall: completed (400 steps of 0.0005 s"
    )
    assert impedance.startswith("paper: impedance control on planar3 against circular wall: completed")
    assert "law (8)" not in impedance
    assert len(robust.splitlines()) == 3 and "error rms" in robust.splitlines()[1]
    assert robust.splitlines()[2].startswith("  backend: compiled (its native code built or loaded in")
    assert impedance.splitlines()[2].startswith("  backend: compiled")  # impedance has its form too
    assert "orientation" not in robust + impedance  # position tasks


def test_format_summary_gives_a_pose_tasks_orientation_error_in_degrees() -> None:
    """rms and max of the angle of R_d Rᵀ, after the position error, on the same line."""
    t = np.linspace(0.0, 1.0, 5)
    zeros = np.zeros((len(t), 3))
    e_R = np.radians([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, -3.0], [0.0, 0.0, 0.0]])
    result = pinforce.Result(
        t, zeros, zeros, zeros, zeros, zeros, zeros, zeros, zeros, 0.25, "rk4", orientation_error=e_R
    )
    result.metadata = {"scenario": "pose", "controller": "robust", "robot": "ur5", "environment": "none"}
    lines = pinforce.format_summary(result).splitlines()
    assert len(lines) == 2
    rms = np.sqrt((1.0 + 4.0 + 9.0) / 5)
    assert f"final 0.00 mm; orientation rms {rms:.2f}°, max 3.00°; max |U| 0.00 N·m" in lines[1], lines[1]


def _titles(monkeypatch) -> dict[str, list[str]]:
    """The axes titles of every figure written, by file name."""
    titles: dict[str, list[str]] = {}
    save = plots._save

    def record(fig: Any, path: Path, *args: Any, **kwargs: Any) -> None:
        titles[Path(path).name] = [ax.get_title() for ax in fig.axes]
        save(fig, path, *args, **kwargs)

    monkeypatch.setattr(plots, "_save", record)
    return titles


@pytest.mark.parametrize(("kind", "title"), [("robust", "law (8)"), ("impedance", "impedance control")])
def test_write_outputs_writes_the_files_and_figures_of_the_law_run(
    runs, tmp_path: Path, monkeypatch, kind: str, title: str
) -> None:
    setup, result = runs[kind]
    titles = _titles(monkeypatch)
    out = pinforce.write_outputs(result, setup, tmp_path / kind)
    assert out == tmp_path / kind
    assert FIGURES == ("fig1_path.png", "fig2_control.png", "fig3_error_force.png", "fig4_joints.png")
    assert {p.name for p in out.iterdir()} == {"summary.json", "trajectory.npz", *FIGURES}
    for name in FIGURES:
        data = (out / name).read_bytes()
        print(f"{kind} {name}: {len(data)} bytes")
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert set(titles) == set(FIGURES)
    for name in FIGURES:
        assert any(title in t for t in titles[name]), (name, titles[name])
    assert titles["fig2_control.png"][0] == f"Joint torques (Fig. 2)\nof {title}"
    other = "impedance control" if kind == "robust" else "law (8)"
    assert not any(other in t for ts in titles.values() for t in ts)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controller_title"] == title
    loaded = pinforce.Result.load(out)
    assert set(loaded.terms) == set(result.terms) and (loaded.V is None) == (result.V is None)


def test_a_3d_runs_path_is_drawn_in_its_plane(tmp_path: Path, monkeypatch) -> None:
    ur5 = ROOT / "examples" / "scenarios" / "ur5_table.toml"
    scenario = pinforce.load_scenario(ur5, overrides={"simulation.duration": 0.1})
    setup = pinforce.build(scenario)
    titles = _titles(monkeypatch)
    out = pinforce.write_outputs(pinforce.run_simulation(setup), setup, tmp_path / "ur5")
    assert (
        titles["fig1_path.png"][0]
        == "Path in its plane (Fig. 1)\nunder law (8) with the null-space posture term"
    )
    assert (out / "fig1_path.png").stat().st_size > 20_000


def test_a_diverged_run_is_returned_and_written(tmp_path: Path) -> None:
    scenario = pinforce.load_scenario(PAPER, overrides={"simulation.dt": 4e-3, "simulation.duration": 1.0})
    setup = pinforce.build(scenario, allow_unstable=True)  # past the step-size preflight
    result = pinforce.run_simulation(setup)  # never raises on divergence
    assert result.status == "diverged" and 1 < len(result.t) < 251
    out = pinforce.write_outputs(result, setup, tmp_path / "diverged")
    assert json.loads((out / "summary.json").read_text())["status"] == "diverged"
    assert "diverged" in pinforce.format_summary(result)


def test_the_adaptive_reference_run() -> None:
    scenario = pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.05})
    setup = pinforce.build(scenario)
    reference = pinforce.run_simulation(setup, reference=True)
    fixed = pinforce.run_simulation(setup)
    assert (
        reference.integrator == "solve_ivp:DOP853" and reference.summary()["integrator"] == "solve_ivp:DOP853"
    )
    assert reference.summary()["condition_10"]["holds"] and reference.V is not None
    assert np.abs(reference.X - fixed.X).max() < 1e-7


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_run_shows_its_progress_on_a_terminal_only(monkeypatch: pytest.MonkeyPatch) -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.2}))
    with progress_bar(setup) as progress:  # not a terminal: no bar
        assert progress is None
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    seen: list[int] = []
    with progress_bar(setup, delay=0.0) as progress:
        assert progress is not None

        def report(done: int, steps: int) -> None:
            seen.append(done)
            progress(done, steps)

        pinforce.run_simulation(setup, progress=report, backend="python")  # compiled: one call, no steps
    shown = terminal.getvalue()
    assert "paper" in shown and "step" in shown  # the bar, named after the scenario
    assert seen[-1] == 400 and len(seen) == 101


needs_worker = pytest.mark.skipif(
    not hasattr(os, "fork") or cpus() < 2, reason="a figure worker needs fork and two CPUs"
)


@needs_worker
def test_a_figure_worker_writes_the_same_files_as_a_run_without_one(runs, tmp_path: Path) -> None:
    """Forked before the files are written (as `pinforce run` forks it before the simulation), it draws
    every figure, byte for byte as this process would."""
    setup, result = runs["robust"]
    alone = pinforce.write_outputs(result, setup, tmp_path / "alone")
    with figure_worker_for(setup) as worker:
        assert worker is not None
        beside = pinforce.write_outputs(result, setup, tmp_path / "beside", worker)
        assert worker.pid == 0  # answered and reaped
    names = {p.name for p in alone.iterdir()}
    assert names == {p.name for p in beside.iterdir()} == {"summary.json", "trajectory.npz", *FIGURES}
    for name in FIGURES:
        assert (alone / name).read_bytes() == (beside / name).read_bytes(), name


@needs_worker
def test_the_figures_are_drawn_here_when_the_worker_fails(runs, tmp_path: Path) -> None:
    """A worker that draws nothing and fails, leaving a temporary file behind: this process draws every
    figure itself, and the stray is gone."""
    setup, result = runs["robust"]

    def fail(task: tuple[pinforce.Result, Path], part: int, parts: int) -> None:
        (task[1] / ".fig2_control.stray.png").write_bytes(b"half")
        raise RuntimeError("no figure")

    worker = FigureWorker.start(lambda: None, fail)
    assert worker is not None
    out = pinforce.write_outputs(result, setup, tmp_path / "run", worker)
    assert {p.name for p in out.iterdir()} == {"summary.json", "trajectory.npz", *FIGURES}
    assert all((out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for name in FIGURES)


def test_the_terminal_line_gives_the_total_beside_the_simulations_wall_and_the_compile_time(runs) -> None:
    _, compiled_run = runs["robust"]  # compiled, by default
    assert compiled_run.compile_time_s is not None and compiled_run.metadata["backend"] == "compiled"
    result = pinforce.Result(**{**compiled_run.__dict__, "compile_time_s": None})
    plain = pinforce.format_summary(result).splitlines()
    timed = pinforce.format_summary(result, total_s=1.234).splitlines()
    wall = f"{result.wall_time_s:.2f} s wall"
    assert wall in plain[0] and "in all" not in plain[0]
    assert f"{wall}, " in timed[0] and timed[0].endswith("real time; 1.23 s in all)")
    assert timed[1:] == plain[1:]
    compiled = pinforce.Result(**{**result.__dict__, "compile_time_s": 12.5})
    lines = pinforce.format_summary(compiled, total_s=14.0).splitlines()
    assert lines[0] == timed[0].replace("1.23 s in all", "14.00 s in all")
    assert plain[2] == "  backend: compiled"
    assert (
        lines[2]
        == "  backend: compiled (its native code built or loaded in 12.50 s, outside the simulation's wall)"
    )
    assert lines[1] == plain[1] and lines[3:] == plain[3:]
    assert compiled.summary()["compile_time_s"] == 12.5 and "compile_time_s" not in result.summary()


@needs_worker
@pytest.mark.parametrize(
    ("path", "overrides"),
    [
        (PAPER, {"controller.type": "force-position"}),
        (
            ROOT / "examples" / "monitor" / "monitor_step.toml",
            {"adaptation.enabled": True},
        ),  # gains that move
    ],
    ids=["force-position", "adaptation"],
)
def test_a_worker_forked_before_the_simulation_draws_what_this_process_draws_after_it(
    tmp_path: Path, path: Path, overrides: dict[str, object]
) -> None:
    """As `pinforce run` does: the worker holds the set-up as built, the simulation then runs here (the
    adaptive law free to raise its gains meanwhile); its figures are those drawn here from the set-up as
    run."""
    scenario = pinforce.load_scenario(path, overrides={**overrides, "simulation.duration": 0.1})
    setup = pinforce.build(scenario)
    with figure_worker_for(setup) as worker:
        assert worker is not None
        result = pinforce.run_simulation(setup)
        beside = pinforce.write_outputs(result, setup, tmp_path / "beside", worker)
    here = pinforce.write_outputs(result, setup, tmp_path / "here")
    figures = sorted(p.name for p in here.glob("*.png"))
    assert figures == sorted(p.name for p in beside.glob("*.png")) and len(figures) >= 4
    for name in figures:
        assert (here / name).read_bytes() == (beside / name).read_bytes(), name


@needs_worker
def test_a_failed_write_waits_for_the_worker_before_it_is_raised(
    runs, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The arrays cannot be written (a full disk): the error comes out once the worker, which was
    drawing into the same folder, has ended; nothing lands there after it."""
    import errno

    setup, result = runs["robust"]

    def full(self: pinforce.Result, out: Path) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    (tmp_path / "run").mkdir()
    with figure_worker_for(setup) as worker:
        assert worker is not None
        monkeypatch.setattr(pinforce.Result, "save", full)
        with pytest.raises(OSError, match="No space"):
            pinforce.write_outputs(result, setup, tmp_path / "run", worker)
        assert worker.pid == 0  # answered and reaped before the error was raised
    drawn = sorted(p.name for p in (tmp_path / "run").iterdir())
    assert drawn == sorted(FIGURES)  # the worker's figures, whole, and no temporary file
