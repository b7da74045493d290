"""arm_model: the MuJoCo model of a pinforce arm is the law's model. Checked independently of
check_same_model by MuJoCo's own kinematics and dynamics against Pinocchio's at seeded random
states (the end-effector site's pose, the mass matrix M(q), the bias forces C(q, q̇)q̇ + g(q)),
for URDF arms and an MJCF scene, its joints locked or not; what cannot be built is one line.
(The URDF's rewriting, meshes and locked joints: tests/plants/test_mujoco_urdf.py.)"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from helpers import ROOT, ulps
from pinforce.errors import MJCFError, PinforceError, URDFError
from pinforce.plants.mujoco_build import SITE, arm_model, arm_spec, compile_arm
from pinforce.robot.catalog import load_arm
from pinforce.robot.mjcf import mjcf_source
from pinforce.robot.model import Robot

SCENE = ROOT / "examples" / "mjcf" / "planar3_scene.xml"
FINGERS = (("panda_finger_joint1", 0.03), ("panda_finger_joint2", 0.01))


def _robot(name: str) -> Robot:
    if name == "planar3_scene":
        return Robot.from_source(mjcf_source(SCENE), "tip", "xz")
    if name == "panda_open":  # the fingers locked apart: their mass is off the hand's axis
        return load_arm("panda", locked_joints=FINGERS)
    return load_arm(name)


@pytest.mark.parametrize(
    "name", ["planar3", "ur5", "panda", "panda_open", "double_pendulum", "planar3_scene"]
)
def test_mujoco_moves_and_weighs_the_arm_as_pinocchio_does(name: str) -> None:
    robot = _robot(name)
    arm = arm_model(robot)
    m, model = arm.model, robot.model
    assert m.nq == model.nq and sorted(arm.qpos) == list(range(m.nq)) and sorted(arm.dof) == list(range(m.nv))
    assert m.site(arm.site).name == SITE
    d, pd = mujoco.MjData(m), model.createData()
    rng = np.random.default_rng(7)
    for _ in range(4):
        q = rng.uniform(-1.0, 1.0, model.nq)
        v = rng.uniform(-1.0, 1.0, model.nv)
        d.qpos[arm.qpos], d.qvel[arm.dof] = q, v
        mujoco.mj_forward(m, d)
        pin.framesForwardKinematics(model, pd, q)
        pose = pd.oMf[robot.frame_id]
        x = d.site_xpos[arm.site]
        np.testing.assert_allclose(x, pose.translation, rtol=0, atol=ulps(x, pose.translation, 1.0, n=32))
        np.testing.assert_allclose(
            d.site_xmat[arm.site].reshape(3, 3), pose.rotation, rtol=0, atol=ulps(1.0, n=32)
        )
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        Mp = pin.crba(model, pd, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        np.testing.assert_allclose(M[np.ix_(arm.dof, arm.dof)], Mp, rtol=0, atol=1e-12 * np.abs(Mp).max())
        bias = pin.rnea(model, pd, q, v, np.zeros(model.nv))
        np.testing.assert_allclose(d.qfrc_bias[arm.dof], bias, rtol=0, atol=1e-12 * np.abs(bias).max())


def test_a_urdf_joint_is_locked_where_pinocchio_locks_it() -> None:
    """The Panda's fingers locked apart: MuJoCo's hand carries them there (the dynamics above).
    Locked at other values in MuJoCo than in Pinocchio, the lumped hand's centre of mass differs,
    and the check names it."""
    robot = load_arm("panda", locked_joints=FINGERS)
    assert robot.source is not None and arm_model(robot).model.njnt == 7
    shut = dataclasses.replace(robot.source, locked_joints=tuple((name, 0.0) for name, _ in FINGERS))
    elsewhere = Robot(robot.model, robot.end_effector, robot.task_axes, source=shut)
    with pytest.raises(URDFError, match=r"body 'panda_link7' .*: centre of mass \[m\] differs") as caught:
        arm_model(elsewhere)
    assert "\n" not in str(caught.value)


def test_the_plant_may_add_geometry_not_mass() -> None:
    """A tool geom on the arm and a table in the world: the same arm (a geom's mass does not count,
    the bodies' inertias are given). A body added to the arm with a mass is refused, naming it."""
    robot = load_arm("planar3")
    spec = arm_spec(robot)
    site = spec.site(SITE)
    site.parent.add_geom(
        name="tool", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], pos=site.pos, mass=0.1
    )
    spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.4, 0.3, 0.02], mass=5.0)
    arm = compile_arm(spec, robot)
    assert {"tool", "table"} <= {arm.model.geom(g).name for g in range(arm.model.ngeom)}
    heavy = arm_spec(robot)
    site = heavy.site(SITE)
    weight = site.parent.add_body(name="weight", pos=site.pos, mass=0.1, inertia=[1e-5, 1e-5, 1e-5])
    weight.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0])
    with pytest.raises(
        URDFError, match=r"body 'link3' .*mass \[kg\] differs: Pinocchio \[0.6075\], MuJoCo \[0.7075\]"
    ) as caught:
        compile_arm(heavy, robot)
    assert "\n" not in str(caught.value)


def _plate(parent, name: str = "plate") -> None:
    """A wall plate on a slide along z, as a plant builds a sprung wall."""
    plate = parent.add_body(name=name, pos=[0.6, 0, -0.3], mass=0.5, inertia=[1e-3, 1e-3, 1e-3])
    plate.add_joint(name=f"{name}_slide", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], stiffness=120.0)
    plate.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.2, 0.2, 0.01])


def test_a_plant_s_moving_environment_is_named_and_left_out_of_the_check() -> None:
    """A plate on a sprung slide, hanging from the world: refused as a body the arm does not have,
    unless the plant names it as environment; then the arm's index maps skip its joint. Hung from
    the arm, it would change the arm, and is refused even when named."""
    robot = load_arm("planar3")
    spec = arm_spec(robot)
    _plate(spec.worldbody)
    copy = spec.copy()
    with pytest.raises(URDFError, match="body 'plate' is moved by a joint in MuJoCo only"):
        compile_arm(copy, robot)
    arm = compile_arm(spec, robot, environment=["plate"])
    assert arm.model.njnt == 4 and list(arm.qpos) == [0, 1, 2] and list(arm.dof) == [0, 1, 2]
    carried = arm_spec(robot)
    _plate(carried.site(SITE).parent)
    with pytest.raises(URDFError, match="environment body 'plate' hangs from the arm's body 'link3'"):
        compile_arm(carried, robot, environment=["plate"])
    with pytest.raises(URDFError, match=r"environment bodies \['wall'\] are not bodies"):
        compile_arm(arm_spec(robot), robot, environment=["wall"])


def test_a_robot_without_a_file_is_refused() -> None:
    text = (ROOT / "robots" / "planar3" / "planar3.urdf").read_text()
    with pytest.raises(PinforceError, match="the MuJoCo plant needs the file of robot"):
        arm_model(Robot.from_urdf_text(text, "tip", "xz"))


@pytest.mark.parametrize(("joint", "value"), [("wrist", 0.4), ("elbow", -0.7), ("shoulder", 1.0)])
def test_a_scene_joint_is_locked_where_pinocchio_locks_it(tmp_path: Path, joint: str, value: float) -> None:
    """A hinge of the scene locked at a value, its axis moved off the body's origin (so that the
    turn is about the joint's line, not the body's frame): MuJoCo's arm without it moves and
    weighs as Pinocchio's reduced model; the joint's motor goes with it."""
    text = SCENE.read_text().replace(
        f'<joint name="{joint}" type="hinge"', f'<joint name="{joint}" pos="0.02 0 0.01" type="hinge"'
    )
    path = tmp_path / "scene.xml"
    path.write_text(text)
    robot = Robot.from_source(mjcf_source(path, [(joint, value)]), "tip", "xz")
    arm = arm_model(robot)
    m, model = arm.model, robot.model
    assert [m.joint(j).name for j in range(m.njnt)] == list(model.names)[1:] and m.nu == 2
    d, pd = mujoco.MjData(m), model.createData()
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-1.0, 1.0, model.nq)
        d.qpos[arm.qpos] = q
        mujoco.mj_forward(m, d)
        pin.framesForwardKinematics(model, pd, q)
        x = pd.oMf[robot.frame_id].translation
        np.testing.assert_allclose(d.site_xpos[arm.site], x, rtol=0, atol=ulps(x, 1.0, n=32))
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        Mp = pin.crba(model, pd, q)
        np.testing.assert_allclose(M, np.triu(Mp) + np.triu(Mp, 1).T, rtol=0, atol=1e-12 * np.abs(Mp).max())


def test_a_scene_joint_that_cannot_be_locked_is_one_line(tmp_path: Path) -> None:
    tendon = '<tendon><fixed><joint joint="elbow" coef="1"/><joint joint="wrist" coef="1"/></fixed></tendon>'
    path = tmp_path / "scene.xml"
    path.write_text(SCENE.read_text().replace("<actuator>", tendon + "<actuator>"))
    with pytest.raises(
        MJCFError, match=r"MJCF .*: cannot lock joint 'wrist' in a model with tendons"
    ) as caught:
        arm_model(Robot.from_source(mjcf_source(path, [("wrist", 0.2)]), "tip", "xz"))
    assert "\n" not in str(caught.value) and str(path) in str(caught.value)
