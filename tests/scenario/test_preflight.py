"""The step-size preflight predicts where the simulation diverges, and refuses what would."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import pinforce
from helpers import KINOVA, PAPER, ROOT
from pinforce.cli.main import main
from pinforce.scenario.build import build
from pinforce.scenario.load import load_scenario
from pinforce.scenario.preflight import SAFETY, StepWarning, suggest
from pinforce.simulation.simulate import simulate

SCENARIOS = sorted((ROOT / "examples" / "scenarios").glob("*.toml"))
BRACKET = 0.2  # the measured threshold lies within ±20 % of the predicted limit


def _kinova_starter(tmp_path: Path) -> Path:
    from pinforce.robot.inspect import inspect_arm

    path = tmp_path / "kinova.toml"
    text = inspect_arm(str(KINOVA)).toml()
    path.write_text(text.replace("\nduration = 2.5\n", "\nduration = 0.5\n"))
    return path


def _diverges(setup: pinforce.scenario.build.Setup, dt: float, integrator: str) -> bool:
    duration = round(setup.scenario.simulation.duration / dt) * dt
    result = simulate(setup.loop, setup.q0, duration=duration, dt=dt, integrator=integrator)
    return result.status == "diverged"


def _threshold(path: Path, environment: str | None, integrator: str) -> tuple[float, float]:
    """(predicted largest stable dt, measured threshold by bisection on dt between ±25 % of it)."""
    overrides = {"simulation.duration": 1.5, "simulation.integrator": integrator}
    setup = build(load_scenario(path, environment, overrides))
    assert setup.step is not None
    predicted = setup.step.dt_max
    low, high = 0.75 * predicted, 1.25 * predicted
    assert not _diverges(setup, low, integrator) and _diverges(setup, high, integrator)
    for _ in range(3):
        mid = 0.5 * (low + high)
        low, high = (low, mid) if _diverges(setup, mid, integrator) else (mid, high)
    return predicted, 0.5 * (low + high)


CASES = [
    (PAPER, "paper-model", "rk4"),
    (PAPER, "wall", "rk4"),
    (PAPER, "paper-model", "euler"),
    (ROOT / "examples" / "scenarios" / "ur5_table.toml", None, "rk4"),
    (ROOT / "examples" / "scenarios" / "panda_table.toml", None, "rk4"),
]


@pytest.mark.parametrize(("path", "environment", "integrator"), CASES, ids=lambda c: getattr(c, "stem", c))
def test_the_predicted_step_limit_brackets_the_measured_divergence(
    path: Path, environment: str | None, integrator: str
) -> None:
    predicted, measured = _threshold(path, environment, integrator)
    print(f"{path.stem} {environment} {integrator}: predicted {predicted:.4g} s, measured {measured:.4g} s")
    assert measured == pytest.approx(predicted, rel=BRACKET)


@pytest.mark.skipif(KINOVA is None, reason="example-robot-data's Kinova URDF is not installed")
def test_the_kinovas_step_limit_brackets_its_divergence(tmp_path: Path) -> None:
    predicted, measured = _threshold(_kinova_starter(tmp_path), None, "rk4")
    print(f"kinova: predicted {predicted:.4g} s, measured {measured:.4g} s")
    assert measured == pytest.approx(predicted, rel=BRACKET)


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pinforce", "run", "--no-viewer", *args], capture_output=True, text=True
    )


@pytest.mark.skipif(KINOVA is None, reason="example-robot-data's Kinova URDF is not installed")
def test_the_kinova_at_one_millisecond_is_refused_with_a_step_that_runs(tmp_path: Path) -> None:
    """The first-hour case: the shipped 1 ms diverged after a few steps; now it is refused first."""
    scenario = str(_kinova_starter(tmp_path))
    refused = _run(scenario, "--out", str(tmp_path / "a"), "--set", "simulation.dt=1e-3")
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1, refused.stderr
    assert "simulation.dt = 0.001 s is unstable" in refused.stderr and "--allow-unstable" in refused.stderr
    suggested = refused.stderr.split("set simulation.dt = ")[1].split(",")[0]
    ran = _run(scenario, "--out", str(tmp_path / "b"), "--set", f"simulation.dt={suggested}")
    assert ran.returncode == 0, ran.stderr
    assert pinforce.Result.load(tmp_path / "b").status == "completed"
    forced = _run(scenario, "--out", str(tmp_path / "c"), "--set", "simulation.dt=1e-3", "--allow-unstable")
    assert forced.returncode == 1 and "diverged" in forced.stderr


KINOVA_POSE = ROOT / "examples" / "scenarios" / "kinova_table_pose.toml"
STIFF_HAND = {"controller.Kp_rot": [200.0, 200.0, 200.0], "controller.Kv_rot": [4.0, 4.0, 4.0]}
POST_MORTEM = "the closed loop linearised along this run allows a step of at most "


@pytest.mark.skipif(KINOVA is None, reason="example-robot-data's Kinova URDF is not installed")
@pytest.mark.parametrize(
    ("overrides", "asked"),
    [({"simulation.dt": 1e-3}, "0.001"), (STIFF_HAND, "0.0005")],
    ids=["1-ms", "stiff-hand"],
)
def test_the_kinova_pose_tasks_start_is_refused_at_the_limit_its_own_run_finds(
    overrides: dict[str, object], asked: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Both diverged within 0.04 s while the reference's IK postures allowed 1.1 ms and 0.546 ms:
    the arm settling into the table at the start binds, and the preflight now sees it."""
    sets = [item for key, value in overrides.items() for item in ("--set", f"{key}={json.dumps(value)}")]
    out = tmp_path / "refused"
    status = main(["run", str(KINOVA_POSE), "--no-viewer", "--out", str(out), *sets])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert f"simulation.dt = {asked} s is unstable" in err and "in the start's transient" in err, err
    assert not out.exists()
    predicted = float(err.split("here is about ")[1].split(" s")[0])
    scenario = load_scenario(KINOVA_POSE, overrides={**overrides, "simulation.duration": 0.1})
    result = pinforce.run_simulation(build(scenario, allow_unstable=True))
    assert result.status == "diverged" and result.t[-1] < 0.04, result.message
    post_mortem = float(result.message.split(POST_MORTEM)[1].split(" s")[0])
    print(f"kinova pose {asked} s: predicted {predicted:.4g} s, post-mortem {post_mortem:.4g} s")
    assert predicted == pytest.approx(post_mortem, rel=BRACKET)


def test_the_papers_500_hz_hold_is_refused_and_1_khz_runs_with_a_warning(tmp_path: Path) -> None:
    """docs/convergence.md: a zero-order hold at 2 ms destabilises the paper's Kv; 1 ms is its edge."""
    short = ("--set", "simulation.duration=0.3")
    refused = _run(
        str(PAPER), "--out", str(tmp_path / "a"), *short, "--set", "simulation.control_period=0.002"
    )
    assert refused.returncode == 2 and "control_period = 0.002 s (500 Hz) is unstable" in refused.stderr
    assert "largest stable period of the held law at dt = 0.0005 s is 0.001 s" in refused.stderr
    edge = _run(str(PAPER), "--out", str(tmp_path / "b"), *short, "--set", "simulation.control_period=0.001")
    assert edge.returncode == 0 and "warning: simulation.control_period = 0.001 s" in edge.stderr
    found = json.loads((tmp_path / "b" / "summary.json").read_text())["step_preflight"]
    assert found["control_period_max_s"] == pytest.approx(1e-3) and found["integrator"] == "rk4"


def test_a_held_law_whose_measurement_is_late_is_refused_where_it_diverges(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """docs/monitor.md: the paper's gains at 1 kHz with a 1 ms delay diverge at t = 0.0275 s. The
    preflight models the delay and refuses it; at 2 kHz, the same one-period delay runs."""
    late = ["--set", "uncertainty.delay_steps=1", "--set", "simulation.duration=0.3"]
    argv = ["run", str(PAPER), "--no-viewer", *late, "--set", "simulation.control_period=0.001"]
    status = main([*argv, "--out", str(tmp_path / "a")])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert "control_period = 0.001 s (1000 Hz) is unstable" in err and "its measurement 1 period late" in err
    assert "set simulation.control_period = 0.0005" in err and not (tmp_path / "a").exists()
    assert main([*argv, "--out", str(tmp_path / "b"), "--allow-unstable"]) == 1
    assert "diverged" in capsys.readouterr().err
    faster = ["run", str(PAPER), "--no-viewer", *late, "--set", "simulation.control_period=0.0005"]
    assert main([*faster, "--out", str(tmp_path / "c")]) == 0
    found = json.loads((tmp_path / "c" / "summary.json").read_text())["step_preflight"]
    assert found["delay_steps"] == 1 and found["control_period_max_s"] == pytest.approx(5e-4)


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_the_shipped_scenarios_pass_the_preflight_without_a_warning(path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", StepWarning)
        setup = build(load_scenario(path))
    assert setup.step is not None and setup.step.asked <= SAFETY * setup.step.limit


def test_allowing_instability_skips_the_preflight() -> None:
    scenario = load_scenario(PAPER, overrides={"simulation.dt": 3e-3})
    assert build(scenario, allow_unstable=True).step is None
    with pytest.raises(pinforce.errors.UnstableStep, match=r"simulation\.dt = 0\.003 s is unstable"):
        build(scenario)


@pytest.mark.parametrize(
    ("limit", "duration", "expected"), [(5.12e-4, 2.5, 2.5e-4), (1.53e-3, 1.5, 1e-3), (0.1, 3.0, 0.05)]
)
def test_a_suggested_step_is_round_below_the_safety_margin_and_divides_the_run(
    limit: float, duration: float, expected: float
) -> None:
    step = suggest(limit, duration)
    assert step == pytest.approx(expected) and step <= SAFETY * limit
    assert abs(duration / step - round(duration / step)) < 1e-9


def test_no_suggestion_below_a_limit_of_zero() -> None:
    assert suggest(0.0, 1.0) == 0.0


def test_a_run_whose_posture_leaves_the_references_is_told_its_step_was_the_cause() -> None:
    """Force/position on the redundant planar3: its self-motion flips the elbow away from the posture
    inverse kinematics follows, and the real limit (1.5 ms) is below the predicted one (2.1 ms).
    The preflight only warns at 1.6 ms; the divergence then names the limit along the run."""
    overrides = {"controller.type": "force-position", "simulation.dt": 1.6e-3, "simulation.duration": 1.6}
    with pytest.warns(StepWarning):
        setup = build(load_scenario(PAPER, overrides=overrides))
    assert setup.step is not None and setup.step.dt_max > 1.6e-3
    result = pinforce.run_simulation(setup)
    assert result.status == "diverged"
    clause = "the closed loop linearised along this run allows a step of at most "
    assert clause in result.message
    assert float(result.message.split(clause)[1].split(" s")[0]) < 1.6e-3


def test_a_loop_that_is_unstable_by_itself_gets_no_word_about_its_step() -> None:
    """Model (7) far beyond condition (10) at the shipped step: the divergence is the loop's own."""
    overrides = {
        "environment.delta_Ke": [3000.0, 3000.0],
        "controller.Kv": [20.0, 20.0],
        "simulation.max_joint_speed": 2.0,
    }
    result = pinforce.run_simulation(
        build(load_scenario(PAPER, "paper-model", overrides), allow_unstable=True)
    )
    assert result.status == "diverged" and "linearised along this run" not in result.message
