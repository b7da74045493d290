"""The arm in MuJoCo: meshes resolved, locked joints welded, the tool at the end-effector frame."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from pinforce.plants.mujoco_arm import arm_spec, check_arm, compile_spec, tool_mount, urdf_for_mujoco
from pinforce.plants.mujoco_model import model_differences
from pinforce.robot.catalog import load_arm


def test_the_panda_with_its_fingers_welded_is_pinocchio_s_reduced_arm() -> None:
    robot = load_arm("panda")
    assert robot.source is not None and robot.source.locked_joints  # the fingers
    model = compile_spec(arm_spec(robot), "the Panda")
    assert model.njnt == robot.n == 7
    assert model_differences(robot.model, model) == []
    check_arm(robot, model)  # raises nothing


def test_every_mesh_is_given_to_mujoco_as_an_existing_file() -> None:
    robot = load_arm("ur5")
    text = urdf_for_mujoco(robot)
    meshes = [m.get("filename", "") for m in ET.fromstring(text).iter("mesh")]
    assert meshes and all(Path(m).is_absolute() and Path(m).is_file() for m in meshes)
    model = compile_spec(arm_spec(robot), "the UR5")
    assert model.nmesh > 0 and not any(model.geom_contype) and not any(model.geom_conaffinity)


def test_the_tool_sits_at_the_end_effector_frame_in_any_posture() -> None:
    robot = load_arm("ur5")
    spec = arm_spec(robot)
    body, pos, quat = tool_mount(robot, compile_spec(spec, "the UR5"))
    spec.body(body).add_site(name="tool", pos=pos, quat=quat)
    model = compile_spec(spec, "the UR5")
    data = mujoco.MjData(model)
    q = np.random.default_rng(7).uniform(-2.0, 2.0, robot.n)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    pdata = robot.model.createData()
    pin.framesForwardKinematics(robot.model, pdata, q)
    ee = pdata.oMf[robot.frame_id]
    np.testing.assert_allclose(data.site_xpos[0], ee.translation, atol=1e-12 * 4)
    np.testing.assert_allclose(data.site_xmat[0].reshape(3, 3), ee.rotation, atol=1e-12 * 4)
