"""pinforce inspect: what an arm is, and a starter scenario that runs as is."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import pinforce
from helpers import KINOVA, PLANAR3
from pinforce.robot.inspect import inspect_arm, suggest_end_effector
from pinforce.robot.urdf import model_from_urdf


def test_planar3_is_described_as_its_readme_says() -> None:
    found = inspect_arm(str(PLANAR3))
    text = found.text()
    assert found.end_effector == "tip" and found.task_axes == "xz" and len(found.joints) == 3
    assert found.total_mass == pytest.approx(3.49, abs=0.01)  # robots/planar3/README.md
    assert found.reach == pytest.approx(1.0, abs=0.02)  # links of 0.40 + 0.35 + 0.25 m
    for fragment in ("shoulder", "elbow", "wrist", "suggested end effector: tip", "reach about"):
        assert fragment in text


def test_the_suggested_end_effector_is_the_tool_frame_of_a_published_arm() -> None:
    assert inspect_arm("ur5").end_effector == "tool0"
    assert suggest_end_effector(model_from_urdf(PLANAR3)) == "tip"


def _run_starter(arm: str, tmp_path: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    toml = subprocess.run(
        [sys.executable, "-m", "pinforce", "inspect", arm, "--toml"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    scenario = tmp_path / "starter.toml"
    scenario.write_text(toml)
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "pinforce",
            "run",
            str(scenario),
            "--no-viewer",
            "--out",
            str(tmp_path / "r"),
            *extra,
        ],
        capture_output=True,
        text=True,
    )


@pytest.mark.parametrize("arm", [str(PLANAR3), "ur5"])
def test_the_starter_scenario_runs_as_is(arm: str, tmp_path: Path) -> None:
    proc = _run_starter(arm, tmp_path)
    assert proc.returncode == 0, proc.stderr
    result = pinforce.Result.load(tmp_path / "r")
    assert result.status == "completed" and float(result.error.max()) < 0.03  # follows its 0.1 m circle


@pytest.mark.skipif(KINOVA is None, reason="example-robot-data's Kinova URDF is not installed")
def test_the_kinovas_starter_chooses_a_step_that_does_not_diverge(tmp_path: Path) -> None:
    """At the shipped 1 ms the Kinova diverged within 6 ms; the starter's step keeps it stable."""
    found = inspect_arm(str(KINOVA))
    assert found.dt < 1e-3
    proc = _run_starter(str(KINOVA), tmp_path, "--set", "simulation.duration=0.5")
    assert proc.returncode == 0, proc.stderr
    assert pinforce.Result.load(tmp_path / "r").status == "completed"


def test_neither_a_file_nor_a_name_is_one_line(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "pinforce", "inspect", "nowhere"], capture_output=True, text=True
    )
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "neither a URDF file nor an arm of the catalogue" in proc.stderr
