"""The arm of a scenario in MuJoCo: its URDF read by MuJoCo's compiler, meshes resolved, checked
equal to Pinocchio's model, and the tool as a small contact geom at the end-effector frame.

The URDF goes to MuJoCo as pinforce read it, with four changes so that MuJoCo builds the same arm:

- every ``<mesh filename>`` is resolved to its file (``package://`` against the source's package
  dirs, :func:`~pinforce.robot.sources.resolve_mesh`) and MuJoCo keeps the path
  (``strippath="false"``);
- ``inertiafromgeom="false"``, ``balanceinertia="false"``: masses and inertias are the URDF's
  ``<inertial>`` only, as Pinocchio reads them; fixed links are fused (``fusestatic``);
- the joints pinforce locks (``[robot] locked_joints``, the Panda's fingers) are removed, their
  bodies welded at the locked value (a slide of axis a at value s moves the body by R a s; a
  hinge turns it by (a, s) about the joint's anchor);
- the arm's own geoms collide with nothing (contype = conaffinity = 0): only the tool touches.

Then :func:`~pinforce.plants.mujoco_model.check_same_model` compares MuJoCo's model with
Pinocchio's body by body (masses, inertias, joint axes and limits, to 1e-9): a difference is one
:class:`MuJoCoModelError` line naming the body. MuJoCo's own output is kept off the terminal.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from pinforce.errors import PinforceError
from pinforce.plants.mujoco_model import check_same_model
from pinforce.robot.model import Robot
from pinforce.robot.sources import resolve_mesh
from pinforce.robot.urdf import quiet_stderr, read_urdf

TOOL = "pinforce_tool"  # the name of the tool's contact geom
COLLIDES, TOUCHED = 1, 1  # contype of the tool, conaffinity of the environment's geoms
DROPPED = ("gazebo", "transmission")  # URDF elements that are not the arm


class MuJoCoModelError(PinforceError):
    """MuJoCo cannot build the scenario's model, or builds another arm than Pinocchio's (exit 2)."""


@contextmanager
def quiet_mujoco(what: str) -> Iterator[None]:
    """MuJoCo's stderr silenced, and its error turned to one :class:`MuJoCoModelError` line."""
    try:
        with quiet_stderr():
            yield
    except PinforceError:
        raise
    except Exception as exc:  # MuJoCo's compiler raises ValueError (its text spans lines)
        reason = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        raise MuJoCoModelError(f"MuJoCo cannot build {what}: {reason or type(exc).__name__}") from None


def urdf_for_mujoco(robot: Robot) -> str:
    """The robot's URDF text for MuJoCo's compiler: meshes resolved, the compiler options above."""
    source = robot.source
    if source is None or not source.urdf:
        raise MuJoCoModelError(
            f"the MuJoCo plant builds the arm from its URDF file; robot '{robot.name}' has none "
            "(give [robot] urdf or name)"
        )
    urdf = Path(source.urdf)
    try:
        root = ET.fromstring(read_urdf(urdf))
    except ET.ParseError as exc:
        raise MuJoCoModelError(f"MuJoCo cannot read URDF {urdf}: {exc}") from None
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        found = resolve_mesh(name, urdf, source.package_dirs)
        if found is None:
            raise MuJoCoModelError(
                f"mesh '{name}' of {urdf} not found "
                f"(package dirs: {', '.join(source.package_dirs) or 'none'})"
            )
        mesh.set("filename", str(found.resolve()))
    for element in [e for e in root if e.tag in DROPPED or e.tag == "mujoco"]:
        root.remove(element)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(
        extension,
        "compiler",
        strippath="false",
        discardvisual="true",
        fusestatic="true",
        balanceinertia="false",
        inertiafromgeom="false",
        autolimits="true",
    )
    return ET.tostring(root, encoding="unicode")


def arm_spec(robot: Robot) -> Any:
    """``mujoco.MjSpec`` of the robot's arm: the URDF read, locked joints welded, arm geoms inert."""
    import mujoco

    label = f"the arm of {robot.source.urdf if robot.source else robot.name}"
    with quiet_mujoco(label):
        spec = mujoco.MjSpec.from_string(urdf_for_mujoco(robot))
    assert robot.source is not None  # urdf_for_mujoco refused a robot without one
    for name, value in robot.source.locked_joints:
        weld(spec, name, value)
    for geom in spec.geoms:  # kept, meshes read, colliding with nothing
        geom.contype, geom.conaffinity = 0, 0
    spec.compiler.discardvisual = False  # the URDF's <visual> are gone already; the compiler would drop these
    return spec


def weld(spec: Any, joint_name: str, value: float) -> None:
    """Remove joint ``joint_name`` from ``spec``, its body fixed where the joint at ``value`` puts it."""
    import mujoco

    joint = spec.joint(joint_name)
    if joint is None:
        raise MuJoCoModelError(
            f"cannot lock joint '{joint_name}': MuJoCo's reading of the URDF has no such joint"
        )
    body = joint.parent
    quat = np.array(body.quat, dtype=float)
    flat = np.empty(9)
    mujoco.mju_quat2Mat(flat, quat)
    R = flat.reshape(3, 3)
    axis = np.array(joint.axis, dtype=float) / np.linalg.norm(joint.axis)
    if joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
        body.pos = np.array(body.pos) + R @ axis * value
    elif joint.type == mujoco.mjtJoint.mjJNT_HINGE:
        turn = np.empty(4)
        mujoco.mju_axisAngle2Quat(turn, axis, value)
        anchor = np.array(joint.pos, dtype=float)
        turned = np.empty(9)
        mujoco.mju_quat2Mat(turned, turn)
        body.pos = np.array(body.pos) + R @ (anchor - turned.reshape(3, 3) @ anchor)
        new = np.empty(4)
        mujoco.mju_mulQuat(new, quat, turn)
        body.quat = new
    else:
        raise MuJoCoModelError(f"cannot lock joint '{joint_name}': it is neither a hinge nor a slide")
    for equality in list(spec.equalities):  # a <mimic> of the joint (the Panda's second finger)
        if joint_name in (equality.name1, equality.name2):
            spec.delete(equality)
    spec.delete(joint)


def compile_spec(spec: Any, what: str) -> Any:
    """``spec.compile()`` with MuJoCo's output silenced; :class:`MuJoCoModelError` if it fails."""
    with quiet_mujoco(what):
        return spec.compile()


def check_arm(robot: Robot, mj_model: Any) -> None:
    """:func:`check_same_model` of Pinocchio's and MuJoCo's arm as a :class:`MuJoCoModelError`."""
    try:
        check_same_model(robot.model, mj_model)
    except PinforceError as exc:
        where = robot.source.urdf if robot.source else robot.name
        raise MuJoCoModelError(f"MuJoCo reads another arm than Pinocchio from {where}: {exc}") from None


def tool_mount(robot: Robot, mj_model: Any) -> tuple[str, np.ndarray, np.ndarray]:
    """Where the end-effector frame sits on MuJoCo's body: (body name, pos (3,) [m], quat (4,)),
    from both models at the reference configuration (Pinocchio's neutral, MuJoCo's qpos0)."""
    import mujoco

    model = robot.model
    frame = model.frames[robot.frame_id]
    joint = model.names[frame.parentJoint]
    if frame.parentJoint == 0:
        raise MuJoCoModelError(
            f"end effector '{robot.end_effector}' is fixed to the world: no joint moves it"
        )
    j = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    if j < 0:
        raise MuJoCoModelError(
            f"MuJoCo's model has no joint '{joint}', which moves end effector '{robot.end_effector}'"
        )
    body = int(mj_model.jnt_bodyid[j])
    data = mujoco.MjData(mj_model)
    mujoco.mj_kinematics(mj_model, data)
    world_body = pin.SE3(data.xmat[body].reshape(3, 3).copy(), data.xpos[body].copy())
    pdata = model.createData()
    pin.framesForwardKinematics(model, pdata, pin.neutral(model))
    relative = world_body.actInv(pdata.oMf[robot.frame_id])
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, relative.rotation.reshape(-1).copy())
    return mj_model.body(body).name, relative.translation.copy(), quat


def joint_addresses(robot: Robot, mj_model: Any) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's qpos and dof addresses (n,) of Pinocchio's coordinates, joint by joint by name."""
    import mujoco

    model = robot.model
    qadr, vadr = np.zeros(model.nq, dtype=int), np.zeros(model.nv, dtype=int)
    for j in range(1, model.njoints):
        k = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, model.names[j])
        joint = model.joints[j]
        if k < 0 or joint.nq != 1 or joint.nv != 1:
            raise MuJoCoModelError(f"joint '{model.names[j]}' has no one-coordinate counterpart in MuJoCo")
        qadr[joint.idx_q], vadr[joint.idx_v] = mj_model.jnt_qposadr[k], mj_model.jnt_dofadr[k]
    return qadr, vadr
