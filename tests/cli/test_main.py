"""The command line, through real processes: the contract files and exit codes, and
one clear line with exit status 2 for each kind of bad input; the listings of
``pinforce types``, ``--version`` and each command's help."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PAPER_CONDITION_10, ROOT, assert_one_line_error

CONTRACT_KEYS = {
    "scenario",
    "robot",
    "controller",
    "controller_title",
    "terms",
    "environment",
    "environment_title",
    "environment_params",
    "surface",
    "preconditions",
    "duration_s",
    "steps",
    "dt_s",
    "rms_error_m",
    "max_error_m",
    "final_error_m",
    "max_abs_torque_nm",
    "max_force_n",
    "rms_force_n",
    "wall_time_s",
    "real_time_factor",
}
CONTRACT_ARRAYS = {"t", "q", "v", "X", "Xdot", "Xd", "Xd_dot", "U", "F"}
FILES = {
    *("summary.json", "trajectory.npz"),
    *("fig1_path.png", "fig2_control.png", "fig3_error_force.png", "fig4_joints.png"),
}
LYAPUNOV_LAWS = {"robust", "pd"}  # the laws with condition (10) and the Lyapunov function (17)
CONTROLLERS = {"robust", "pd", "impedance", "sliding-mode", "force-position"}
PAPER_RUN = ("run", "examples/scenarios/paper.toml")
README_RUN = (  # the README's tour: any key from the command line
    "run",
    "examples/scenarios/paper.toml",
    "--no-viewer",
    "--set",
    "controller.type=impedance",
    "--set",
    "environment.delta_Ke=[200, 400]",
)


def _run(*args: str | Path, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=ROOT, env=env
    )


def _pinforce(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return _run("-m", "pinforce", *args)


def _check_outputs(out: Path, environment: str, steps: int, controller: str = "robust") -> dict:
    """The run folder's files and summary keys; arrays of steps + 1 samples, the law's terms among them."""
    assert FILES <= {p.name for p in out.iterdir()}
    summary = json.loads((out / "summary.json").read_text())
    assert CONTRACT_KEYS <= summary.keys()
    assert summary["environment"] == environment and summary["steps"] == steps
    assert summary["controller"] == controller
    terms = {term["name"] for term in summary["terms"]}
    with np.load(out / "trajectory.npz") as npz:
        arrays = CONTRACT_ARRAYS | terms | ({"V"} if controller in LYAPUNOV_LAWS else set())
        assert arrays == set(npz.files)
        assert all(npz[name].shape[0] == steps + 1 for name in arrays)
    if controller in LYAPUNOV_LAWS:
        assert set(summary["condition_10"]) >= {"holds", "margin", "eigenvalues"}
        assert summary["preconditions"]["condition_10"] == summary["condition_10"]
        assert "K1" in summary
    else:
        assert "condition_10" not in summary and "K1" not in summary
    if controller == "robust":
        assert {"U_pd", "U_robust", "sigma"} == terms
    return summary


@pytest.mark.parametrize("environment", ["wall", "paper-model"])
def test_example_writes_every_contract_file(tmp_path: Path, environment: str) -> None:
    out = tmp_path / "run"
    proc = _run("examples/circle_track.py", "--no-viewer", "--out", out, "--env", environment)
    assert proc.returncode == 0, proc.stderr
    assert "condition (10) holds" in proc.stdout
    summary = _check_outputs(out, environment, 3000)
    assert summary["condition_10"] == PAPER_CONDITION_10
    assert 0 < summary["wall_time_s"] < 60 and summary["real_time_factor"] > 0
    assert (out / "fig3_error_force.png").stat().st_size > 10_000


def test_pinforce_run_writes_the_contract_files(tmp_path: Path) -> None:
    out = tmp_path / "run"
    command = Path(sys.executable).with_name("pinforce")  # the console script of pyproject.toml
    proc = subprocess.run(
        [str(command), "run", "examples/scenarios/paper.toml", "--no-viewer", "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "condition (10) holds" in proc.stdout
    summary = _check_outputs(out, "wall", 3000)
    assert summary["condition_10"] == PAPER_CONDITION_10
    assert summary["environment_params"]["radius"] == 0.76 and summary["surface"]["vertices"]


BAD_INPUTS = {
    "missing URDF": ({"robot": {"urdf": "no/such/arm.urdf"}}, ["URDF file not found", "arm.urdf"]),
    "unknown frame": ({"robot": {"end_effector": "gripper"}}, ["frame 'gripper' not found", "tip", "link3"]),
    "gain shape": ({"controller": {"Kp": [300.0, 500.0, 1.0]}}, ["gain Kp has shape (3,)", "expected 2"]),
    "Kv not positive definite": (
        {"controller": {"Kv": [200.0, -5.0]}},
        ["controller.Kv must be > 0 N·s/m", "its smallest eigenvalue is -5"],
    ),
    "condition (10) broken": (
        {"controller": {"Kp": [100.0, 500.0]}},
        ["condition (10) is broken", "[-20, 350]", "--allow-unstable"],
    ),
    "unknown key": ({"controller": {"Kd": [1.0, 1.0]}}, ["unknown key 'controller.Kd'", "Kp, Kv"]),
    "unknown environment key": (
        {"environment": {"stiffness": 3.0}},
        ["unknown key 'environment.stiffness'", "the keys allowed in [environment] are", "depth, damping"],
    ),
    "old wall subtable": (
        {"environment": {"wall": {"depth": 0.01}}},
        ["unknown key 'environment.wall'", "the keys allowed in [environment] are"],
    ),
    "old impedance subtable": (
        {"controller": {"impedance": {"inertia": 1.0}}},
        ["unknown key 'controller.impedance'", "the keys allowed in [controller] are"],
    ),
    "target out of reach": ({"trajectory": {"radius": 1.5}}, ["out of reach", "planar3"]),
    "ill-typed value": ({"simulation": {"dt": "fast"}}, ["simulation.dt must be a number", "'fast'"]),
    "zero step": ({"simulation": {"dt": 0}}, ["simulation.dt must be >= 1e-07 s, got 0"]),
    "negative friction": (
        {"environment": {"friction": -0.2}},
        ["environment.friction must be >= 0, got -0.2"],
    ),
    "duration not whole steps": (
        {"simulation": {"duration": 0.20001}},
        ["simulation.duration 0.20001 s is not a whole number of steps of dt = 0.0005 s"],
    ),
    "unknown choice": (
        {"simulation": {"integrator": "midpoint"}},
        ["simulation.integrator must be one of rk4, euler, got 'midpoint'"],
    ),
    "unknown controller type": (
        {"controller": {"type": "nonsense"}},
        ["unknown controller type 'nonsense'", "force-position, impedance, pd, robust, sliding-mode"],
    ),
    "class that does not import": (
        {"controller": {"type": "nowhere:Thing"}},
        ["controller type 'nowhere:Thing'", "module 'nowhere' does not import"],
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_gets_one_line_and_status_2(scenario_file, tmp_path: Path, case: str) -> None:
    changes, fragments = BAD_INPUTS[case]
    proc = _pinforce("run", scenario_file(changes), "--no-viewer", "--out", tmp_path / "out")
    assert_one_line_error(proc, *fragments)
    assert not (tmp_path / "out").exists(), "bad input left its --out folder behind"


def test_bad_input_without_out_leaves_no_folder(scenario_file, tmp_path: Path) -> None:
    """A run refused while it is built makes no fresh folder under runs/ either."""
    path = scenario_file({"controller": {"Kp": [300.0, 500.0, 1.0]}})
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, "-m", "pinforce", "run", str(path), "--no-viewer"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=120,
    )
    assert_one_line_error(proc, "gain Kp has shape (3,)")
    assert not (tmp_path / "runs").exists(), sorted(map(str, (tmp_path / "runs").rglob("*")))


def test_out_holding_another_run_needs_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "out"
    short = ("--no-viewer", "--set", "simulation.duration=0.05", "--out", out)
    assert _pinforce(*PAPER_RUN, *short).returncode == 0
    before = (out / "summary.json").read_bytes()
    again = _pinforce(*PAPER_RUN, *short, "--set", "controller.type=pd")
    assert_one_line_error(again, "holds another run", "--overwrite")
    assert (out / "summary.json").read_bytes() == before
    replaced = _pinforce(*PAPER_RUN, *short, "--set", "controller.type=pd", "--overwrite")
    assert replaced.returncode == 0, replaced.stderr
    assert json.loads((out / "summary.json").read_text())["controller"] == "pd"


def test_overwrite_keeps_the_old_run_whole_until_the_new_one_is_complete(
    good_run: Path, tmp_path: Path
) -> None:
    """``cp -r good ow``; --overwrite with bad input (exit 2), then with a run that diverges (exit 1): the old
    files are byte-identical after both, and the diverged run's results are beside, in ow.partial."""
    ow = tmp_path / "ow"
    before = _copy(good_run, ow)
    bad = _pinforce(*PAPER_RUN, "--no-viewer", "--out", ow, "--overwrite", "--set", "trajectory.radius=5")
    assert_one_line_error(bad, "out of reach")
    assert _contents(ow) == before and sorted(p.name for p in tmp_path.iterdir()) == ["ow"]
    sets = ("--set", "simulation.dt=4e-3", "--set", "simulation.duration=1.5", "--allow-unstable")
    diverged = _pinforce(*PAPER_RUN, "--no-viewer", "--out", ow, "--overwrite", *sets)
    assert diverged.returncode == 1, diverged.stderr
    partial = tmp_path / "ow.partial"
    (line,) = diverged.stderr.strip().splitlines()
    assert "diverged at t = " in line and line.endswith(f"results up to then were written in {partial}")
    assert f"results in {partial} ({ow} keeps its previous run)" in diverged.stdout
    assert _contents(ow) == before
    assert json.loads((partial / "summary.json").read_text())["status"] == "diverged"


def test_a_pose_tasks_run_reports_and_draws_its_orientation_error(tmp_path: Path) -> None:
    """The terminal line gives the orientation error's rms and max in degrees beside the position error's,
    and the folder holds fig6_orientation.png; a position run written over it with --overwrite leaves
    neither."""
    pytest.importorskip("example_robot_data")
    out = tmp_path / "out"
    short = ("--no-viewer", "--set", "simulation.duration=0.2", "--out", out)
    pose = _pinforce("run", "examples/scenarios/ur5_table_pose.toml", *short)
    assert pose.returncode == 0, pose.stderr
    summary = json.loads((out / "summary.json").read_text())
    rms, worst = (np.degrees(summary[f"{k}_orientation_error_rad"]) for k in ("rms", "max"))
    (line,) = [ln for ln in pose.stdout.splitlines() if "error rms" in ln]
    assert f"mm; orientation rms {rms:.2f}°, max {worst:.2f}°; max |U|" in line, line
    assert 0.0 < rms <= worst < 1.0  # degrees: the tool is held down
    assert FILES | {"fig6_orientation.png"} <= {p.name for p in out.iterdir()}
    position = _pinforce(*PAPER_RUN, *short, "--overwrite")
    assert position.returncode == 0, position.stderr
    assert "orientation" not in position.stdout
    assert {p.name for p in out.iterdir()} == FILES


def test_malformed_urdf_through_the_command_line(scenario_file, tmp_path: Path) -> None:
    urdf = tmp_path / "broken.urdf"
    urdf.write_text("<robot name='broken'><link name='a'>")
    proc = _pinforce(
        "run", scenario_file({"robot": {"urdf": str(urdf)}}), "--no-viewer", "--out", tmp_path / "o"
    )
    assert_one_line_error(proc, "malformed URDF", "broken.urdf", "not well-formed XML")


def test_missing_and_invalid_scenario_files(tmp_path: Path) -> None:
    assert_one_line_error(_pinforce("run", tmp_path / "none.toml", "--no-viewer"), "scenario file not found")
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\nurdf = 1")
    assert_one_line_error(_pinforce("run", bad, "--no-viewer"), "not valid TOML")


def test_set_overrides_scenario_keys_and_is_recorded(scenario_file, tmp_path: Path) -> None:
    out = tmp_path / "out"
    sets = ["controller.type=impedance", "simulation.duration=0.2", "environment.delta_Ke=[40, 80]"]
    proc = _pinforce("run", scenario_file(), "--no-viewer", "--out", out, *(f"--set={s}" for s in sets))
    assert proc.returncode == 0, proc.stderr
    summary = _check_outputs(out, "wall", 400, controller="impedance")
    assert summary["controller"] == "impedance" and summary["delta_Ke"] == [[40.0, 0.0], [0.0, 80.0]]
    assert summary["environment_params"]["delta_Ke"] == [[40.0, 0.0], [0.0, 80.0]]
    assert summary["overrides"] == {
        "controller.type": "impedance",
        "simulation.duration": 0.2,
        "environment.delta_Ke": [40, 80],
    }
    bad = _pinforce("run", scenario_file(), "--no-viewer", "--set", "controller.Kd=3", "--out", out)
    assert_one_line_error(bad, "unknown key 'controller.Kd'")
    assert_one_line_error(_pinforce("run", scenario_file(), "--no-viewer", "--set", "Kp"), "is not KEY=VALUE")


def test_set_reaches_the_flat_keys_of_a_type(scenario_file, tmp_path: Path) -> None:
    """A key of the sliding-mode law is a flat key of [controller], refused by name when out of range."""
    out = tmp_path / "out"
    sets = ["controller.type=sliding-mode", "controller.boundary_layer=0.05", "simulation.duration=0.2"]
    proc = _pinforce("run", scenario_file(), "--no-viewer", "--out", out, *(f"--set={s}" for s in sets))
    assert proc.returncode == 0, proc.stderr
    summary = _check_outputs(out, "wall", 400, controller="sliding-mode")
    assert summary["overrides"]["controller.boundary_layer"] == 0.05
    assert summary["controller_title"] == "sliding-mode control"
    sets[1] = "controller.boundary_layer=-1"
    bad = _pinforce("run", scenario_file(), "--no-viewer", "--out", out, *(f"--set={s}" for s in sets))
    assert_one_line_error(bad, "controller.boundary_layer must be >= 0")


def test_env_switches_the_environment_type(tmp_path: Path) -> None:
    """--env none: free space, the wall's keys of the file tolerated; a type whose keys are missing, or an
    unknown type, is one line."""
    out = tmp_path / "out"
    proc = _pinforce(
        *PAPER_RUN, "--no-viewer", "--env", "none", "--set", "simulation.duration=0.2", "--out", out
    )
    assert proc.returncode == 0, proc.stderr
    summary = _check_outputs(out, "none", 400)
    assert summary["environment_title"] == "free space" and summary["surface"] is None
    assert summary["max_force_n"] == 0.0
    missing = _pinforce(*PAPER_RUN, "--no-viewer", "--env", "plane", "--out", tmp_path / "plane")
    assert_one_line_error(missing, "missing key 'environment.point'")
    unknown = _pinforce(*PAPER_RUN, "--no-viewer", "--env", "nonsense", "--out", tmp_path / "nonsense")
    assert_one_line_error(
        unknown, "unknown environment type 'nonsense'", "none, paper-model, paper-model-step, plane, wall"
    )
    assert not (tmp_path / "plane").exists() and not (tmp_path / "nonsense").exists()


def test_the_readmes_impedance_run_exits_0(tmp_path: Path) -> None:
    """Impedance control against the (passive) wall has no condition (10): the README's command runs."""
    out = tmp_path / "out"
    proc = _pinforce(*README_RUN, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "condition (10)" not in proc.stdout and "impedance control" in proc.stdout
    summary = _check_outputs(out, "wall", 3000, controller="impedance")
    assert summary["preconditions"] == {} and summary["status"] == "completed"
    assert summary["delta_Ke"] == [[200.0, 0.0], [0.0, 400.0]]


def test_the_readmes_run_under_law_8_breaks_condition_10(tmp_path: Path) -> None:
    """The same stiffness under law (8): Kp − Ke − ΔKe = [0, 0] breaks condition (10), one line, status 2."""
    args = [a if a != "controller.type=impedance" else "controller.type=robust" for a in README_RUN]
    proc = _pinforce(*args, "--out", tmp_path / "out")
    assert_one_line_error(proc, "condition (10) is broken", "[0, 0]", "--allow-unstable")
    assert not (tmp_path / "out").exists()


def test_allow_unstable_runs_gains_that_break_condition_10(scenario_file, tmp_path: Path) -> None:
    path = scenario_file({"controller": {"Kp": [100.0, 500.0]}, "simulation": {"duration": 0.2}})
    out = tmp_path / "out"
    proc = _pinforce("run", path, "--no-viewer", "--allow-unstable", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "condition (10) is broken" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["condition_10"]["holds"] is False
    assert summary["preconditions"]["condition_10"]["holds"] is False


def test_divergence_writes_partial_results_and_exits_1(scenario_file, tmp_path: Path) -> None:
    out = tmp_path / "out"
    proc = _pinforce(
        "run", scenario_file({"simulation": {"dt": 4e-3}}), "--no-viewer", "--allow-unstable", "--out", out
    )
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "diverged at t = " in lines[0] and "Traceback" not in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged" and 0 < summary["steps"] < 375
    assert (out / "fig1_path.png").exists()
    with np.load(out / "trajectory.npz") as npz:
        assert len(npz["t"]) == summary["steps"] + 1 and len(npz["sigma"]) == summary["steps"] + 1


# A law of law (8)'s that says where the run is, and waits there (for a signal, or for a file to appear), for
# the tests that stop a run in one phase: its import (the scenario is loaded), its constructor (the run is
# built, its folder locked), its hundredth evaluation once the simulation has started (the stepping loop), its
# label once the loop has run (the summary is being made). The phase is $PINFORCE_TEST_PHASE; each prints
# its name when reached.
WAITING_LAW = """
import os, time
from pathlib import Path
from pinforce import signals
from pinforce.control.robust import RobustTrackingController

PHASE, GO = os.environ.get("PINFORCE_TEST_PHASE", ""), os.environ.get("PINFORCE_TEST_GO", "")


def reached(phase):
    if phase == PHASE:
        print(phase, flush=True)
        deadline = time.monotonic() + 60.0
        while signals.received() is None and not (GO and Path(GO).exists()) and time.monotonic() < deadline:
            time.sleep(0.01)  # a signal raises here, or is noted (received) where it waits


reached("import")


class Waiting(RobustTrackingController):
    def __init__(self, gains):
        reached("build")
        super().__init__(gains)
        self.calls = 0

    def compute(self, state, ref):
        if signals.started():
            self.calls += 1
            if self.calls == 100:  # some 25 steps of RK4 into the loop
                reached("loop")
        return super().compute(state, ref)

    @property
    def label(self):
        if self.calls:
            reached("summary")
        return super().label
"""
SIGNALS = {"ctrl-c": (signal.SIGINT, 130, "Ctrl-C"), "sigterm": (signal.SIGTERM, 143, "SIGTERM")}
SIGNALS["sighup"] = (signal.SIGHUP, 129, "SIGHUP")
NOTHING_WRITTEN = "stopped before the simulation started ({}); nothing was written"


@pytest.fixture
def waiting(scenario_file, tmp_path: Path):
    """``waiting(phase, *args, duration=...)``: a run of the waiting law (Popen), once it has printed that it
    reached ``phase``; ``pinforce run``, or examples/circle_track.py with ``example``. Its scenario is in
    tmp_path/scenario, the folder the law is imported from."""
    folder = tmp_path / "scenario"
    folder.mkdir()
    (folder / "waiting_law.py").write_text(WAITING_LAW)
    procs: list[subprocess.Popen[str]] = []

    def start(
        phase: str,
        *args: str | Path,
        duration: float = 0.05,
        cwd: Path = ROOT,
        go: Path | None = None,
        example: bool = False,
    ):
        changes = {"controller": {"type": "waiting_law:Waiting"}, "simulation": {"duration": duration}}
        path = scenario_file(changes)
        path = path.rename(folder / path.name)
        env = dict(os.environ, MPLBACKEND="Agg", PINFORCE_TEST_PHASE=phase, PINFORCE_TEST_GO=str(go or ""))
        program = (
            [str(ROOT / "examples" / "circle_track.py"), "--scenario"]
            if example
            else ["-m", "pinforce", "run"]
        )
        # the Python path: the waiting law's side effects are its own code's, which a compiled run skips
        command = [sys.executable, *program, str(path), "--no-viewer", "--backend", "python", *map(str, args)]
        proc = subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd, env=env
        )
        procs.append(proc)
        assert proc.stdout is not None
        for line in proc.stdout:  # the condition: the law says it has reached the phase
            if line.strip() == phase:
                return proc
        raise AssertionError(f"the run never reached {phase}: {proc.communicate(timeout=60)[1]}")

    yield start
    for proc in procs:
        if proc.poll() is None:
            proc.kill()
        proc.communicate()


def _stopped(proc: subprocess.Popen[str], signum: int, status: int) -> str:
    """Send ``signum``; the one line on stderr once the process has exited with ``status``."""
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == status, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


@pytest.fixture(scope="module")
def good_run(tmp_path_factory) -> Path:
    """A finished run's folder, to copy (``cp -r good ow``) and try to overwrite."""
    good = tmp_path_factory.mktemp("good") / "good"
    done = _pinforce(*PAPER_RUN, "--no-viewer", "--set", "simulation.duration=0.05", "--out", good)
    assert done.returncode == 0, done.stderr
    return good


def _copy(good: Path, to: Path) -> dict[str, bytes]:
    """``cp -r good to``; the files and their bytes."""
    import shutil

    shutil.copytree(good, to)
    return _contents(to)


def _contents(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir()}


# phase, the signal, and where: into a fresh --out, under runs/ (no --out), or over a previous run
EARLY = {
    "import": ("import", "ctrl-c", "out"),
    "build": ("build", "sigterm", "out"),
    "build-fresh": ("build", "sighup", "runs"),
    "build-overwrite": ("build", "ctrl-c", "overwrite"),
}


@pytest.mark.parametrize("case", sorted(EARLY))
def test_a_signal_before_the_simulation_writes_nothing_and_says_so(
    waiting, good_run: Path, tmp_path: Path, case: str
) -> None:
    """Loading the scenario (no folder yet), building the run (its folder made and locked): the folder made
    is removed again, a previous run in it is untouched, and the line says nothing was written."""
    phase, how, where = EARLY[case]
    signum, status, name = SIGNALS[how]
    out = tmp_path / "out"
    before = _copy(good_run, out) if where == "overwrite" else {}
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    args = () if where == "runs" else ("--out", out, "--overwrite")
    proc = waiting(phase, *args, cwd=cwd)
    assert _stopped(proc, signum, status) == "pinforce: " + NOTHING_WRITTEN.format(name)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["cwd", "scenario"] + (["out"] if before else [])
    )
    assert list(cwd.iterdir()) == []  # no runs/ folder either
    if before:
        assert _contents(out) == before


@pytest.mark.parametrize("how", sorted(SIGNALS))
def test_ctrl_c_writes_what_it_has(waiting, good_run: Path, tmp_path: Path, how: str) -> None:
    """The stepping loop stops and its samples are written; over a previous run (--overwrite, the SIGHUP case)
    the incomplete run does not replace it: it goes beside, to out.partial."""
    signum, status, name = SIGNALS[how]
    out = tmp_path / "out"
    before = _copy(good_run, out) if how == "sighup" else {}
    proc = waiting("loop", "--out", out, "--overwrite", duration=1.0)
    line = _stopped(proc, signum, status)
    where = tmp_path / "out.partial" if before else out
    assert line.startswith("pinforce: interrupted at t = ") and line.endswith(
        f" ({name}); results up to then were written in {where}"
    )
    summary = json.loads((where / "summary.json").read_text())
    assert summary["status"] == "interrupted" and 0 < summary["duration_s"] < 1.0
    with np.load(where / "trajectory.npz") as npz:
        assert len(npz["t"]) == summary["steps"] + 1
    assert FILES <= {p.name for p in where.iterdir()}
    if before:
        assert _contents(out) == before


def test_the_example_says_truly_what_it_wrote(waiting, tmp_path: Path) -> None:
    """examples/circle_track.py, stopped while building (nothing written, no folder), then in its loop."""
    out = tmp_path / "out"
    early = waiting("build", "--out", out, example=True)
    assert _stopped(early, signal.SIGTERM, 143) == "pinforce: " + NOTHING_WRITTEN.format("SIGTERM")
    assert not out.exists()
    looping = waiting("loop", "--out", out, duration=1.0, example=True)
    line = _stopped(looping, signal.SIGINT, 130)
    assert line.startswith("pinforce: interrupted at t = ") and line.endswith(f"were written in {out}")
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"


def test_a_signal_once_the_loop_has_ended_waits_for_the_files(waiting, tmp_path: Path) -> None:
    """While the summary is made, then the files written, a signal waits: every file is written, and the
    line says so."""
    out = tmp_path / "out"
    proc = waiting("summary", "--out", out)
    line = _stopped(proc, signal.SIGTERM, 143)
    assert line == f"pinforce: interrupted (SIGTERM); results computed so far were written in {out}"
    assert json.loads((out / "summary.json").read_text())["status"] == "completed"
    assert {p.name for p in out.iterdir()} == FILES


@pytest.mark.parametrize("how", sorted(SIGNALS))
def test_view_hold_exits_with_the_signals_status(good_run: Path, tmp_path: Path, how: str) -> None:
    """``pinforce view RUN --hold`` replays until a signal, then exits 130, 143 or 129, saying so."""
    pytest.importorskip("meshcat")
    signum, status, name = SIGNALS[how]
    run = tmp_path / "run"
    _copy(good_run, run)
    command = [sys.executable, "-m", "pinforce", "view", str(run), "--hold"]
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env
    )
    try:
        assert proc.stdout is not None
        for line in proc.stdout:  # the condition: the viewer is up and replaying
            if line.startswith("viewer at "):
                break
        else:
            raise AssertionError(f"no viewer URL printed: {proc.communicate(timeout=60)[1]}")
        assert _stopped(proc, signum, status) == f"pinforce: viewer stopped ({name})"
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate()


def test_version_prints_the_installed_version() -> None:
    proc = _pinforce("--version")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"pinforce {version('pinforce')}" == f"pinforce {pinforce.__version__}"


def _blocks(listing: str) -> dict[str, list[str]]:
    """The lines of each type in a `pinforce types` listing, by the type's quoted name."""
    blocks: dict[str, list[str]] = {}
    current: list[str] = []
    for line in listing.splitlines():
        if line.startswith('  "'):
            current = blocks.setdefault(line.split('"')[1], [line])
        elif line.startswith("      "):
            current.append(line.strip())
        else:
            current = []
    return blocks


def test_types_lists_every_controller_with_its_keys_and_units() -> None:
    proc = _pinforce("types")
    assert proc.returncode == 0, proc.stderr
    assert CONTROLLERS <= set(pinforce.CONTROLLERS.names())
    blocks = _blocks(proc.stdout)
    for name, cls in pinforce.CONTROLLERS:
        assert blocks[name][0].startswith(f'  "{name}": {cls.title}  ('), name
        assert [key.describe() for key in cls.KEYS] == blocks[name][1:], name
    for unit in ("Kp [N/m]", "Kv [N·s/m]", "Lambda [1/s]", "inertia [kg]", "eta [N]", "force_setpoint [N]"):
        assert unit in proc.stdout, unit
    for section in ("[trajectory]", "[controller]", "[environment]", "[robot]", "[simulation]"):
        assert any(line.startswith(section) for line in proc.stdout.splitlines()), section
    assert {"wall", "plane", "paper-model", "none", "circle", "circle3d", "segment", "point"} <= blocks.keys()


def test_types_of_one_kind_lists_only_that_kind() -> None:
    proc = _pinforce("types", "controller")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("[controller] type = ")
    assert set(_blocks(proc.stdout)) == set(pinforce.CONTROLLERS.names())
    assert not [
        line for line in proc.stdout.splitlines() if line.startswith("[") and "[controller]" not in line
    ]


def test_types_of_an_unknown_kind_gets_one_line() -> None:
    assert_one_line_error(
        _pinforce("types", "nonsense"), "unknown kind 'nonsense'", "controller, environment"
    )


DESCRIPTIONS = {
    "run": "run a scenario file",
    "types": "list the controller, environment and trajectory types",
    "robots": "list the arms known by name",
    "view": "replay a finished run",
    "compare": "overlay finished runs",
    "sweep": "run a sweep spec",
}


@pytest.mark.parametrize("command", sorted(DESCRIPTIONS))
def test_each_command_has_a_description(command: str) -> None:
    proc = _pinforce(command, "--help")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"usage: pinforce {command}")
    assert DESCRIPTIONS[command] in proc.stdout.split("\n\n")[1]  # the paragraph after the usage
    top = _pinforce("--help").stdout
    assert command in top and DESCRIPTIONS[command] in " ".join(top.split())


def test_robots_lists_the_known_arms() -> None:
    proc = _pinforce("robots")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0].split() == ["name", "dof", "end", "effector", "task", "axes", "note"]
    assert "double_pendulum" in proc.stdout and "[robot] urdf = PATH" in proc.stdout


def test_bench_is_no_longer_a_command() -> None:
    """The benchmark is the script benchmarks/bench_step.py (tests/benchmarks/test_bench_step.py)."""
    assert_one_line_error(_pinforce("bench", "--quick"), "invalid choice: 'bench'", "'run', 'types'")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [((), "required: COMMAND"), (("run",), "required: scenario"), (("run", "x.toml", "--speed"), "--speed")],
)
def test_usage_errors_get_one_line(args: tuple[str, ...], fragment: str) -> None:
    assert_one_line_error(_pinforce(*args), fragment, "--help")


def test_two_runs_into_one_folder_at_once_never_mix(waiting, tmp_path: Path) -> None:
    """The second live writer is refused, naming the first one's PID; the first run's files are whole."""
    out, go = tmp_path / "D", tmp_path / "go"
    first = waiting("build", "--out", out, go=go)  # its folder is locked, and it waits for the go
    second = _pinforce(*PAPER_RUN, "--no-viewer", "--out", out, "--set", "simulation.duration=0.1")
    assert_one_line_error(second, f"another run (PID {first.pid}) is writing")
    go.touch()
    _, err = first.communicate(timeout=120)
    assert first.returncode == 0, err
    with np.load(out / "trajectory.npz") as npz:
        assert len(npz["t"]) == 101  # the first run's, whole
    assert json.loads((out / "summary.json").read_text())["steps"] == 100
    assert not (out / ".pinforce.lock").exists()


def test_sweep_takes_the_backend_it_is_told(tmp_path: Path) -> None:
    from helpers import TINY_SWEEP

    spec = tmp_path / "grid.toml"
    spec.write_text(TINY_SWEEP.split('[[part]]\nname = "noise"')[0])
    done = _pinforce("sweep", spec, "--out", tmp_path / "out", "--no-progress", "--backend", "compiled")
    assert done.returncode == 0, done.stderr
    info = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert (info["compiled_runs"], info["python_runs"]) == (4, 0)
    bad = _pinforce("sweep", spec, "--out", tmp_path / "bad", "--backend", "numba")
    assert bad.returncode == 2 and "invalid choice: 'numba'" in bad.stderr
