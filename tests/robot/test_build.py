"""The model of a source: ``locked_joints`` hold joints at a value and remove them from the model,
for a URDF file, its text and a catalogue arm, and through ``[robot] locked_joints`` of a scenario."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PAPER, PLANAR3, ulps
from pinforce.cli.main import main


def test_a_locked_joint_leaves_the_model_and_holds_its_value(robot: pinforce.Robot) -> None:
    wrist = 0.3
    for locked in (
        pinforce.Robot.from_urdf(PLANAR3, "tip", "xz", locked_joints=[("wrist", wrist)]),
        pinforce.Robot.from_urdf_text(PLANAR3.read_text(), "tip", "xz", locked_joints=[("wrist", wrist)]),
    ):
        assert locked.n == 2 and list(locked.model.names) == ["universe", "shoulder", "elbow"]
        q = np.array([0.4, -0.7])
        X, X_full = locked.position(q), robot.position(np.append(q, wrist))
        np.testing.assert_allclose(X, X_full, rtol=0, atol=ulps(1.0, 8))
    assert locked.source is None  # a text has no file, as before


def test_a_catalogue_arm_takes_locked_joints_beside_its_own() -> None:
    panda = pinforce.load_arm("panda", locked_joints=[("panda_joint7", 0.5)])
    assert panda.n == 6 and "panda_joint7" not in list(panda.model.names)
    assert dict(panda.source.locked_joints) == {  # type: ignore[union-attr]
        "panda_finger_joint1": 0.0,
        "panda_finger_joint2": 0.0,
        "panda_joint7": 0.5,
    }


def test_robot_locked_joints_through_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    argv = ["run", str(PAPER), "--no-viewer", "--out", str(out), "--set", "simulation.duration=0.05"]
    status = main(
        [*argv, "--set", "robot.locked_joints={wrist = 0.3}", "--set", "robot.start_posture=[0.5, -1.0]"]
    )
    assert status == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dof"] == 2 and summary["robot_locked_joints"] == {"wrist": 0.3}


BAD = {  # --set value of robot.locked_joints, and what the one line says
    "a joint it lacks": ("{gripper = 0.0}", "cannot lock joint 'gripper'", "it has shoulder, elbow, wrist"),
    "outside the limits": ("{shoulder = 6.0}", "cannot lock joint 'shoulder' at 6", "[-1.5708, 4.7124]"),
    "not a table": ('"wrist"', "robot.locked_joints must be a table", "{jointGripper = 0.0}"),
    "not a number": ('{wrist = "up"}', "robot.locked_joints.wrist must be a number", "'up'"),
    "not finite": ("{wrist = nan}", "robot.locked_joints.wrist must be a number", "nan"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_locked_joints_get_one_line_and_status_2(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    value, *fragments = BAD[case]
    out = tmp_path / "run"
    status = main(
        ["run", str(PAPER), "--no-viewer", "--out", str(out), "--set", f"robot.locked_joints={value}"]
    )
    lines = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and "Traceback" not in lines[0], lines
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    assert not out.exists()
