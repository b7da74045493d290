"""The scene a MuJoCo environment is built into: task coordinates in the world, sprung mounts."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from helpers import ROOT, ulps
from pinforce.plants.mujoco_scene import Scene
from pinforce.robot.model import Robot

Q0 = np.array([0.5, -1.0, -0.5])


def _scene(contact: str = "plate") -> tuple[Scene, Robot]:
    robot = Robot.from_urdf(ROOT / "robots" / "planar3" / "planar3.urdf", "tip", "xz")
    scene = Scene(
        mujoco.MjSpec(),
        robot,
        Q0,
        friction=0.0,
        tool_radius=0.002,
        contact=contact,
        plate_mass=0.01,
        timeconst=1e-3,
    )
    return scene, robot


def test_a_task_point_takes_the_other_world_axis_from_the_tool_at_the_start() -> None:
    scene, robot = _scene()
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, Q0)
    tool = data.oMf[robot.frame_id].translation
    np.testing.assert_array_equal(scene.world_point([0.3, -0.2]), [0.3, tool[1], -0.2])
    np.testing.assert_allclose(scene.world_direction([3.0, 4.0]), [0.6, 0.0, 0.8], rtol=0, atol=ulps(1.0))


def test_a_spring_mount_slides_along_the_stiffness_eigenvectors_with_its_eigenvalues() -> None:
    scene, _ = _scene()
    S = np.array([[150.0, 30.0], [30.0, 90.0]])
    mount = scene.spring_mount([0.1, 0.2], S, 5.0)
    model = scene.spec.compile()
    assert model.njnt == 2 and mount.joints == ["pinforce_env0_slide0", "pinforce_env0_slide1"]
    axes = model.jnt_axis  # world axes (the body is not turned), task rows x and z
    K = sum(k * np.outer(a[[0, 2]], a[[0, 2]]) for k, a in zip(model.jnt_stiffness, axes, strict=True))
    np.testing.assert_allclose(K, S, rtol=0, atol=1e-13 * 150)
    np.testing.assert_array_equal(model.dof_damping, [5.0, 5.0])
    assert model.body_gravcomp[1] == 1.0 and model.body_mass[1] == 0.01


def test_in_the_solref_model_a_mount_is_fixed_and_its_geoms_carry_the_direct_stiffness() -> None:
    scene, _ = _scene("solref")
    mount = scene.mount([0.1, 0.2], [[1.0, 0.0]], [120.0], 5.0)
    scene.contact_geom(mount, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.1, 0.0, 0.0])
    model = scene.spec.compile()
    assert model.njnt == 0
    np.testing.assert_array_equal(model.geom_solref[0], [-120.0, -5.0])
    assert (model.geom_contype[0], model.geom_conaffinity[0], model.geom_condim[0]) == (0, 1, 1)
