"""URDF files: checked before Pinocchio sees them, and loaded with one coordinate per joint."""

from __future__ import annotations

import logging
from pathlib import Path

import pinocchio as pin

from pinforce.errors import URDFError


def model_from_urdf(path: str | Path) -> pin.Model:
    """Pinocchio's model of a URDF file, each continuous joint made a revolute joint without limits.

    Pinocchio gives a continuous joint two coordinates (cos θ, sin θ); as a revolute
    joint it has one, θ, so that q has one coordinate per joint (nq = nv), as the
    integrators, start postures and figures expect. Its effort and velocity limits
    are kept; it has no position limits (:attr:`Robot.position_limits`).
    Raises :class:`URDFError` if Pinocchio cannot load the file.
    """
    import xml.etree.ElementTree as ET

    try:
        model = pin.buildModelFromUrdf(str(path))
        if model.nq == model.nv:
            return model
        root = ET.parse(path).getroot()
        continuous = [j for j in root.iter("joint") if j.get("type") == "continuous"]
        for joint in continuous:
            joint.set("type", "revolute")
            if joint.find("limit") is None:
                ET.SubElement(joint, "limit")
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


def check_urdf(path: Path) -> None:
    """Raise :class:`URDFError` naming the file and the problem if it cannot describe an arm.

    Checks, before Pinocchio sees the file: well-formed XML with a <robot> root,
    values yourdfpy can parse, valid joint types, joints that name existing
    links, one root link, and at least one movable joint.
    """
    import xml.etree.ElementTree as ET

    import yourdfpy

    if not path.is_file():
        raise URDFError(f"URDF file not found: {path}; give the path of an existing .urdf file")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise URDFError(f"malformed URDF {path}: not well-formed XML ({exc})") from None
    if root.tag != "robot":
        raise URDFError(f"malformed URDF {path}: the root element is <{root.tag}>, not <robot>")
    logging.getLogger("yourdfpy").setLevel(logging.CRITICAL)
    try:
        urdf = yourdfpy.URDF.load(
            str(path), build_scene_graph=False, build_collision_scene_graph=False, load_meshes=False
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
