"""URDF files: checked before Pinocchio sees them, and loaded with one coordinate per joint."""

from __future__ import annotations

import logging
import math
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from pinforce.errors import URDFError

MAX_JOINTS = 200  # beyond any arm; a longer chain is a generated file gone wrong


def model_from_urdf(path: str | Path) -> pin.Model:
    """Pinocchio's model of a URDF file (see :func:`model_from_urdf_text`)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise URDFError(f"cannot read URDF {path}: {exc}") from None
    return model_from_urdf_text(text, path)


def model_from_urdf_text(text: str, path: str | Path = "<text>") -> pin.Model:
    """Pinocchio's model of a URDF, each continuous joint made a revolute joint without limits.

    Pinocchio gives a continuous joint two coordinates (cos θ, sin θ); as a revolute
    joint it has one, θ, so that q has one coordinate per joint (nq = nv), as the
    integrators, start postures and figures expect. Its effort and velocity limits
    are kept; it has no position limits (:attr:`Robot.position_limits`). Built from the
    text, so that a sweep's task can carry its URDF to a machine without the file.
    Raises :class:`URDFError` naming ``path`` if Pinocchio cannot load it.
    """
    import xml.etree.ElementTree as ET

    try:
        with _quiet_stderr():  # urdfdom prints its complaints straight to file descriptor 2
            model = pin.buildModelFromXML(text)
        if model.nq == model.nv:
            return model
        root = ET.fromstring(text)
        continuous = [j for j in root.iter("joint") if j.get("type") == "continuous"]
        for joint in continuous:
            joint.set("type", "revolute")
            if joint.find("limit") is None:
                ET.SubElement(joint, "limit")
        with _quiet_stderr():
            revolute = pin.buildModelFromXML(ET.tostring(root, encoding="unicode"))
    except Exception as exc:
        raise URDFError(f"Pinocchio cannot load URDF {path}: {exc}") from exc
    for joint in continuous:
        i, k = model.getJointId(joint.get("name")), revolute.getJointId(joint.get("name"))
        iv, kv = model.joints[i].idx_v, revolute.joints[k].idx_v
        revolute.effortLimit[kv], revolute.velocityLimit[kv] = model.effortLimit[iv], model.velocityLimit[iv]
        kq = revolute.joints[k].idx_q
        revolute.lowerPositionLimit[kq], revolute.upperPositionLimit[kq] = 0.0, 0.0  # none
    return revolute


@contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Send what C++ code writes to file descriptor 2 to nowhere meanwhile."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w", encoding="utf-8") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def check_urdf(path: Path) -> None:
    """Raise :class:`URDFError` naming the file and the problem if it cannot describe an arm
    (see :func:`check_urdf_text`)."""
    if not path.is_file():
        raise URDFError(f"URDF file not found: {path}; give the path of an existing .urdf file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise URDFError(f"cannot read URDF {path}: {exc}") from None
    check_urdf_text(text, path)


def check_urdf_text(text: str, path: Path | str = "<text>") -> None:
    """Raise :class:`URDFError` naming ``path`` and the problem if the URDF ``text`` cannot describe an arm.

    Checks, before Pinocchio sees it: well-formed XML with a <robot> root,
    values yourdfpy can parse, valid joint types, joints that name existing
    links, one root link, at least one movable joint and at most
    :data:`MAX_JOINTS`, and the physics of :func:`check_physics`.
    """
    import io
    import xml.etree.ElementTree as ET

    import yourdfpy

    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise URDFError(f"malformed URDF {path}: not well-formed XML ({exc})") from None
    if root.tag != "robot":
        raise URDFError(f"malformed URDF {path}: the root element is <{root.tag}>, not <robot>")
    logging.getLogger("yourdfpy").setLevel(logging.CRITICAL)
    try:
        urdf = yourdfpy.URDF.load(
            io.BytesIO(text.encode()),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises ValueError, KeyError, ... on bad values
        raise URDFError(f"malformed URDF {path}: {type(exc).__name__}: {exc}") from None
    if not urdf.validate():
        raise URDFError(f"malformed URDF {path}: {urdf._errors[0]}")
    links = {link.name for link in urdf.robot.links}
    if not links:
        raise URDFError(f"malformed URDF {path}: it declares no <link>")
    for joint in urdf.robot.joints:
        for role, name in (("parent", joint.parent), ("child", joint.child)):
            if name not in links:
                raise URDFError(
                    f"malformed URDF {path}: joint '{joint.name}' names {role} link '{name}', "
                    "which does not exist"
                )
    roots = links - {joint.child for joint in urdf.robot.joints}
    if len(roots) != 1:
        raise URDFError(f"malformed URDF {path}: the links must form one tree, found roots {sorted(roots)}")
    if not any(joint.type != "fixed" for joint in urdf.robot.joints):
        raise URDFError(f"URDF {path} has no movable joint; a robot arm needs at least one")
    if len(urdf.robot.joints) > MAX_JOINTS:
        raise URDFError(
            f"URDF {path} has {len(urdf.robot.joints)} joints; pinforce takes at most {MAX_JOINTS}"
        )
    problem = check_physics(urdf.robot)
    if problem:
        raise URDFError(f"URDF {path}: {problem}")


def check_physics(robot: Any) -> str:
    """What no real arm has, in a yourdfpy ``Robot``, or "" if nothing.

    Every <inertial>: a finite mass > 0 and an inertia that is symmetric positive
    definite and meets the triangle inequalities of its principal moments
    (I₁ + I₂ ≥ I₃); links without one, or with mass and inertia written as zeros
    (tool frames of published arms), stay massless. Every joint: a
    finite non-zero axis, finite origins, lower ≤ upper limits, finite effort and
    velocity limits, and no <mimic> (pinforce simulates every joint as actuated).
    """
    for link in robot.links:
        inertial = link.inertial
        if inertial is None:
            continue
        mass = inertial.mass if inertial.mass is not None else 0.0
        inertia = np.asarray(
            inertial.inertia if inertial.inertia is not None else np.zeros((3, 3)), dtype=float
        )
        origin = inertial.origin if inertial.origin is not None else np.eye(4)
        if not (math.isfinite(mass) and np.all(np.isfinite(inertia)) and np.all(np.isfinite(origin))):
            return f"link '{link.name}' has a non-finite mass, inertia or inertial origin"
        if mass == 0.0 and not inertia.any():
            continue  # a massless link written out (a tool frame, say), as published arms do
        if not mass > 0.0:
            return f"link '{link.name}' has mass {mass} kg; a link with mass needs a mass > 0"
        moments = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
        if not moments.min() > 0.0:
            return (
                f"link '{link.name}' has an inertia that is not positive definite (principal moments "
                f"{np.round(moments, 9).tolist()} kg·m²)"
            )
        if moments[0] + moments[1] < moments[2] * (1.0 - 1e-6):
            return (
                f"link '{link.name}' has principal moments {np.round(moments, 9).tolist()} kg·m², "
                "which break the triangle inequality I1 + I2 >= I3: no rigid body has them"
            )
    for joint in robot.joints:
        if joint.mimic is not None:
            return (
                f"joint '{joint.name}' mimics '{joint.mimic.joint}'; pinforce does not simulate mimic "
                "joints: remove the <mimic> (the joint is then actuated on its own)"
            )
        origin = joint.origin if joint.origin is not None else np.eye(4)
        if not np.all(np.isfinite(origin)):
            return f"joint '{joint.name}' has a non-finite origin"
        if joint.type in ("revolute", "continuous", "prismatic"):
            axis = np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], dtype=float)
            if not (np.all(np.isfinite(axis)) and float(np.linalg.norm(axis)) > 1e-12):
                return f"joint '{joint.name}' has axis {axis.tolist()}; give a finite non-zero axis"
        limit = joint.limit
        if limit is None:
            continue
        values = [v for v in (limit.lower, limit.upper, limit.effort, limit.velocity) if v is not None]
        if not all(math.isfinite(v) for v in values):
            return f"joint '{joint.name}' has a non-finite limit"
        if limit.lower is not None and limit.upper is not None and limit.lower > limit.upper:
            return f"joint '{joint.name}' has lower limit {limit.lower} > upper limit {limit.upper}"
        if (limit.effort is not None and limit.effort < 0.0) or (
            limit.velocity is not None and limit.velocity < 0.0
        ):
            return f"joint '{joint.name}' has a negative effort or velocity limit"
    return ""
