"""A gripper found by name, locked by ``pinforce inspect``, and never suggested as the tool frame: the
Unitree Z1 (an arm of example-robot-data outside the catalogue), whose free jaw forced dt = 1e-4 s."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import PLANAR3
from pinforce.cli.main import main
from pinforce.robot.catalog import example_robot_data_file
from pinforce.robot.gripper import gripper_joints
from pinforce.robot.inspect import inspect_arm
from pinforce.robot.urdf_tree import read_tree

Z1 = example_robot_data_file("z1_description/urdf/z1.urdf")
PANDA = example_robot_data_file("panda_description/urdf/panda.urdf")
needs_z1 = pytest.mark.skipif(Z1 is None, reason="example-robot-data has no Z1 here")


def test_gripper_joints_are_found_by_name_and_below_a_named_joint() -> None:
    assert gripper_joints(read_tree(PLANAR3.read_text())) == []
    assert PANDA is not None
    assert gripper_joints(read_tree(PANDA[0].read_text())) == ["panda_finger_joint1", "panda_finger_joint2"]
    limit = '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
    hand = PLANAR3.read_text().replace(
        "</robot>",
        '<link name="palm"/><link name="a"/><link name="b"/>'
        '<joint name="to_palm" type="fixed"><parent link="tip"/><child link="palm"/></joint>'
        f'<joint name="hand_gripper" type="revolute"><parent link="palm"/><child link="a"/>{limit}</joint>'
        f'<joint name="digit" type="revolute"><parent link="a"/><child link="b"/>{limit}</joint></robot>',
    )
    assert gripper_joints(read_tree(hand)) == ["hand_gripper", "digit"]  # digit is below the gripper


@needs_z1
def test_inspect_locks_the_z1s_gripper_and_suggests_no_jaw() -> None:
    assert Z1 is not None
    found = inspect_arm(str(Z1[0]))
    assert found.locked == (("jointGripper", 0.0),) and len(found.joints) == 6
    assert found.end_effector == "link06"  # the flange: not gripperMover (the moving jaw) nor the stator
    assert "gripper joints, locked in the starter ([robot] locked_joints): jointGripper at 0" in found.text()
    toml = found.toml()
    assert 'locked_joints = {"jointGripper" = 0.0}' in toml
    assert 'urdf = "example-robot-data:z1_description/urdf/z1.urdf"' in toml  # no machine's path


@needs_z1
def test_the_z1_starter_runs_at_the_step_it_proposes_larger_than_with_the_gripper_free(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert Z1 is not None
    locked, free = inspect_arm(str(Z1[0])), inspect_arm(str(Z1[0]), lock_gripper=False)
    assert free.locked == () and len(free.joints) == 7
    assert locked.dt > free.dt, (locked.dt, free.dt)  # 2.5e-4 s against 1e-4 s
    scenario, out = tmp_path / "z1.toml", tmp_path / "run"
    scenario.write_text(locked.toml())
    status = main(
        [str(a) for a in ("run", scenario, "--no-viewer", "--out", out, "--set", "simulation.duration=0.05")]
    )
    assert status == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dt_s"] == locked.dt and summary["dof"] == 6
    assert summary["robot_locked_joints"] == {"jointGripper": 0.0}
