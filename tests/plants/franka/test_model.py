"""pinforce's FR3 (the fr3_table scenario: franky-sim's URDF and the hand as [robot.payload]) against the
simulator's MuJoCo model, body by body: the same kinematics to 1e-9, the same inertials to the MJCF's six
significant digits, hand included; and what differs, exactly what docs/real-arm.md lists."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from helpers import ROOT
from pinforce.errors import PinforceError
from pinforce.plants.mujoco_model import model_differences
from pinforce.robot.model import Robot
from pinforce.scenario.build import load_robot
from pinforce.scenario.load import load_scenario

pytest.importorskip("franky_sim")
pytest.importorskip("mujoco")

from pinforce.plants.franka.model import (
    FINGERS,
    NAMES,
    drive_losses,
    simulator_assets,
    simulator_model,
)

FR3_TABLE = ROOT / "examples" / "scenarios" / "fr3_table.toml"
SIX_DIGITS = 2e-6  # fr3.xml writes masses, centres and inertias to six significant digits (relative ≤ 5e-6)
LOSSES = ("armature [kg·m² or kg]", "damping [N·m·s/rad or N·s/m]", "friction [N·m or N]")


@pytest.fixture(scope="module")
def models() -> tuple[Robot, Any]:
    return load_robot(load_scenario(FR3_TABLE)), simulator_model()


def kinds(lines: list[str]) -> set[tuple[str, str]]:
    """(body, quantity) of each difference line."""
    return {(line.split("'")[1], line.split(": ")[1].split(" differs")[0]) for line in lines}


def test_the_same_bodies_joints_and_axes_to_1e_9(models: tuple[Robot, Any]) -> None:
    robot, mj = models
    found = model_differences(robot.model, mj, names=NAMES, locked_joints=FINGERS, tol=1e-9)
    assert not [line for line in found if "twist" in line or " only" in line or "gravity" in line]
    assert ("link3", "limits of joint 'joint3' [rad or m]") not in kinds(found)


def test_inertials_agree_to_the_mjcfs_digits_hand_included_and_only_the_listed_differ(
    models: tuple[Robot, Any],
) -> None:
    """At the MJCF's rounding, the only differences are its drive losses on all seven joints and its
    narrower limits on all but joint 3; link7 with the payload weighs what MuJoCo's link7, hand and
    fingers weigh (1.387143 kg), and without the payload it does not."""
    robot, mj = models
    found = model_differences(robot.model, mj, names=NAMES, locked_joints=FINGERS, tol=SIX_DIGITS)
    expected = {(f"link{i}", f"{what} of joint 'joint{i}'") for i in range(1, 8) for what in LOSSES}
    expected |= {(f"link{i}", f"limits of joint 'joint{i}' [rad or m]") for i in (1, 2, 4, 5, 6, 7)}
    assert kinds(found) == expected
    bare = Robot.from_urdf(simulator_assets() / "fr3_clean.urdf", "link8")
    without = model_differences(bare.model, mj, names=NAMES, locked_joints=FINGERS, tol=SIX_DIGITS)
    assert {q for body, q in kinds(without) if body == "link7"} >= {
        "mass [kg]",
        "centre of mass [m]",
        "inertia about the centre of mass [kg·m²]",
    }
    assert robot.model.inertias[7].mass == pytest.approx(1.387143, rel=SIX_DIGITS)


def test_the_mjcfs_limits_lie_inside_the_urdfs(models: tuple[Robot, Any]) -> None:
    """The simulator's (safe) limits are narrower: a posture inside them is inside the URDF's."""
    import mujoco

    robot, mj = models
    lower, upper = robot.position_limits
    ids = [mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, f"fr3_joint{i}") for i in range(1, 8)]
    ranges = np.array([mj.jnt_range[j] for j in ids])
    narrower = (ranges[:, 0] > lower) & (ranges[:, 1] < upper)
    assert narrower.tolist() == [True, True, False, True, True, True, True]
    assert ranges[2].tolist() == [lower[2], upper[2]]  # joint 3's are the URDF's


def test_the_drive_losses_are_read_from_the_mjcf_in_the_models_joint_order(
    models: tuple[Robot, Any],
) -> None:
    """The values docs/real-arm.md lists: armature 0.195 (joints 1–4) / 0.074 kg·m² (5–7), damping
    0.21 N·m·s/rad, frictionloss 1.137 (1–4), 0.763, 0.44, 0.248 N·m."""
    robot, mj = models
    losses = drive_losses(robot.model, mj)
    assert losses["armature"] == [0.195] * 4 + [0.074] * 3
    assert losses["damping"] == [0.21] * 7
    assert losses["coulomb"] == [1.137] * 4 + [0.763, 0.44, 0.248]
    other = Robot.from_urdf(ROOT / "robots" / "planar3" / "planar3.urdf", "tip")
    with pytest.raises(PinforceError, match=r"the MuJoCo model has no joints \["):
        drive_losses(other.model, mj)
