"""The MuJoCo model of a pinforce arm: the robot's own file compiled by MuJoCo and checked equal
to the law's Pinocchio model, for the MuJoCo plant to simulate.

The plant calls two functions, with its own additions in between::

    spec = arm_spec(robot)       # mujoco.MjSpec: the arm, a site at the end effector
    ...                          # the plant adds the environment, the tool geom, its options
    arm = compile_arm(spec, robot)   # MujocoArm: the model, checked; index maps; the site

or :func:`arm_model` for both at once. What goes in:

- **a URDF robot** (``robot.source.urdf``): its text as MuJoCo is to read it
  (:func:`pinforce.plants.mujoco_urdf.urdf_for_mujoco`: collision meshes resolved, visuals
  dropped, masses from ``<inertial>`` only);
- **an MJCF scene** (``robot.source.mjcf``, :mod:`pinforce.robot.mjcf`): the file itself, with
  its geometry (its environment).

A joint the source locks (the Panda's fingers) is removed and its body turned or moved to the
joint's value (:func:`_lock`), with the joint's actuators and joint equalities, so that MuJoCo
has exactly Pinocchio's joints (a model with tendons is not locked).

At compile, :func:`pinforce.plants.mujoco_model.check_same_model` compares MuJoCo's bodies with
Pinocchio's (masses, inertias, joint axes and limits, to 1e-9): the geoms the plant adds weigh
nothing (the bodies' inertias are given), but a body it adds to the arm with a mass is refused,
naming the arm's body it joins. The site ``end_effector`` sits at
the robot's end-effector frame (placed from both models' reference poses, then checked equal to
Pinocchio's frame at 1e-9 of the arm's size). What cannot be built is one line
(:class:`~pinforce.errors.URDFError` for a URDF, :class:`~pinforce.errors.MJCFError` for a
scene): a mesh that is missing or that MuJoCo cannot read, a joint type it does not support,
a difference between the two models; MuJoCo's own output is kept off the terminal.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator
from contextlib import contextmanager
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from pinforce.errors import MJCFError, PinforceError, URDFError
from pinforce.plants.mujoco_model import HINGE, SLIDE, check_same_model
from pinforce.plants.mujoco_urdf import urdf_for_mujoco
from pinforce.robot.mjcf import mujoco_quiet, one_line
from pinforce.robot.model import Robot
from pinforce.robot.sources import RobotSource

__all__ = ["SITE", "MujocoArm", "arm_model", "arm_spec", "compile_arm"]

SITE = "end_effector"  # the site :func:`arm_spec` puts at the robot's end-effector frame


class MujocoArm(NamedTuple):
    """The compiled arm and how its arrays map to the law's model.

    Attributes:
        model: ``mujoco.MjModel``, checked equal to ``robot.model``.
        qpos: (nq,) int, MuJoCo's qpos address of Pinocchio's q[i].
        dof: (nv,) int, MuJoCo's dof address of Pinocchio's v[i] (and of the torque U[i]).
        site: the id of the site :data:`SITE` at the end-effector frame.
    """

    model: Any
    qpos: np.ndarray
    dof: np.ndarray
    site: int


def arm_model(robot: Robot) -> MujocoArm:
    """The arm's MuJoCo model as it comes: :func:`compile_arm` of :func:`arm_spec`."""
    return compile_arm(arm_spec(robot), robot)


def arm_spec(robot: Robot) -> Any:
    """The editable MuJoCo model (``mujoco.MjSpec``) of the robot's file, with the site :data:`SITE`
    at its end-effector frame; one-line :class:`URDFError` or :class:`MJCFError` if MuJoCo
    cannot read it."""
    import mujoco

    source = _source(robot)
    with _refusing(source):
        if source.mjcf:
            spec = mujoco.MjSpec.from_file(source.mjcf)
        else:
            spec = mujoco.MjSpec.from_string(urdf_for_mujoco(source))
        for name, value in source.locked_joints:
            _lock(spec, name, value, source)
        probe = spec.copy().compile()
    _add_site(spec, probe, robot)
    return spec


def compile_arm(spec: Any, robot: Robot, tol: float = 1e-9, environment: Collection[str] = ()) -> MujocoArm:
    """Compile ``spec`` (from :func:`arm_spec`, with what the plant added) and check it is the
    robot's arm: :func:`~pinforce.plants.mujoco_model.check_same_model` at ``tol``, Pinocchio's
    joints all in MuJoCo, and the site at the end-effector frame. One line if not.
    ``environment``: the bodies the plant added that move on their own (a wall plate on a sprung
    slide), left out of the check; they must hang from the world."""
    import mujoco

    source = _source(robot)
    with _refusing(source):
        model = spec.compile()
        check_same_model(robot.model, model, tol=tol, environment=environment)
    names = list(robot.model.names)[1:]
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in names]
    if -1 in ids:  # check_same_model has matched every other moving body of MuJoCo's to one of these
        raise _error(
            source, f"MuJoCo's joints {[model.joint(j).name for j in range(model.njnt)]} are not {names}"
        )
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SITE)
    arm = MujocoArm(
        model,
        np.array([model.jnt_qposadr[j] for j in ids]),
        np.array([model.jnt_dofadr[j] for j in ids]),
        site,
    )
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    q = pin.neutral(robot.model)
    robot_data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, robot_data, q)
    want = robot_data.oMf[robot.frame_id].translation
    scale = max(1.0, float(np.abs(data.xpos).max()))
    if site < 0 or np.linalg.norm(data.site_xpos[site] - want) > tol * scale:
        raise _error(source, f"the site '{SITE}' is not at the end-effector frame '{robot.end_effector}'")
    return arm


def _lock(spec: Any, name: str, value: float, source: RobotSource) -> None:
    """A hinge or slide, in place, removed and its body turned or moved to ``value`` [rad or m], as
    Pinocchio locks it: the body's frame in its parent becomes T_body · T_joint(value), with
    T_joint = (I, p)·(R(a, θ), 0)·(I, −p) for a hinge of axis a through p (in the body's frame),
    (I, a d) for a slide; the joint's actuators and joint equalities (a URDF's mimic) go with it."""
    import mujoco

    joint = spec.joint(name)
    if joint is None:
        raise _error(source, f"cannot lock joint '{name}': MuJoCo reads no such joint")
    probe_spec = spec.copy()
    probe_spec.compiler.fusestatic = False  # the bodies as the scene writes them, each in its parent
    probe = probe_spec.compile()
    j = mujoco.mj_name2id(probe, mujoco.mjtObj.mjOBJ_JOINT, name)
    b = int(probe.jnt_bodyid[j])
    if probe.body_jntnum[b] != 1 or probe.jnt_type[j] not in (HINGE, SLIDE):
        raise _error(source, f"cannot lock joint '{name}': it is not a hinge or slide alone in its body")
    if list(spec.tendons):
        raise _error(source, f"cannot lock joint '{name}' in a model with tendons: remove them or the lock")
    axis, anchor = probe.jnt_axis[j] / np.linalg.norm(probe.jnt_axis[j]), probe.jnt_pos[j]
    if probe.jnt_type[j] == HINGE:
        turn = pin.SE3(pin.AngleAxis(value, axis).matrix(), np.zeros(3))
        motion = pin.SE3(np.eye(3), anchor) * turn * pin.SE3(np.eye(3), -anchor)
    else:
        motion = pin.SE3(np.eye(3), axis * value)
    placed = pin.SE3(pin.Quaternion(*probe.body_quat[b]).matrix(), probe.body_pos[b].copy()) * motion
    body = spec.body(probe.body(b).name)
    body.pos = placed.translation
    body.quat = _wxyz(placed.rotation)
    body.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
    for actuator in list(spec.actuators):
        if actuator.trntype == mujoco.mjtTrn.mjTRN_JOINT and actuator.target == name:
            spec.delete(actuator)
    for equality in list(spec.equalities):
        if equality.type == mujoco.mjtEq.mjEQ_JOINT and name in (equality.name1, equality.name2):
            spec.delete(equality)
    spec.delete(joint)


def _wxyz(rotation: np.ndarray) -> list[float]:
    """MuJoCo's quaternion (w, x, y, z) of a rotation matrix."""
    quaternion = pin.Quaternion(rotation)
    return [quaternion.w, quaternion.x, quaternion.y, quaternion.z]


def _add_site(spec: Any, probe: Any, robot: Robot) -> None:
    """The site :data:`SITE` on the MuJoCo body of the end-effector frame's joint, at the frame:
    placement in that body = (its world pose at qpos0)⁻¹ · (the frame's at q = neutral)."""
    import mujoco

    frame = robot.model.frames[robot.frame_id]
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, pin.neutral(robot.model))
    world = data.oMf[robot.frame_id]
    if frame.parentJoint == 0:
        body, pose = spec.worldbody, world
    else:
        name = robot.model.names[frame.parentJoint]
        j = mujoco.mj_name2id(probe, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise PinforceError(f"MuJoCo's model has no joint '{name}', which carries '{robot.end_effector}'")
        b = int(probe.jnt_bodyid[j])
        probe_data = mujoco.MjData(probe)
        mujoco.mj_kinematics(probe, probe_data)
        oMb = pin.SE3(pin.Quaternion(*probe_data.xquat[b]).matrix(), probe_data.xpos[b].copy())
        body, pose = spec.body(probe.body(b).name), oMb.actInv(world)
    body.add_site(
        name=SITE,
        pos=pose.translation,
        quat=_wxyz(pose.rotation),
        size=[0.005, 0.005, 0.005],
        group=4,
    )


@contextmanager
def _refusing(source: RobotSource) -> Iterator[None]:
    """What MuJoCo raises, and a model difference, as the source's one-line error; MuJoCo kept
    off the terminal and out of the working folder meanwhile (:func:`~pinforce.robot.mjcf.mujoco_quiet`)."""
    import mujoco

    try:
        with mujoco_quiet():
            yield
    except (URDFError, MJCFError):
        raise
    except PinforceError as exc:
        raise _error(source, str(exc)) from None
    except (ValueError, mujoco.FatalError) as exc:
        raise _error(source, f"MuJoCo cannot build it: {one_line(exc)}") from None


def _error(source: RobotSource, what: str) -> PinforceError:
    """The one-line error of the source's file."""
    if source.mjcf:
        return MJCFError(f"the MuJoCo model of MJCF {source.mjcf}: {what}")
    return URDFError(f"the MuJoCo model of URDF {source.urdf}: {what}")


def _source(robot: Robot) -> RobotSource:
    if robot.source is None:
        raise PinforceError(
            f"the MuJoCo plant needs the file of robot '{robot.name}' (a URDF or MJCF path, not its text)"
        )
    return robot.source
