"""A URDF as MuJoCo is to read it, for the MuJoCo model of the arm (:mod:`pinforce.plants.mujoco_build`).

The text is rewritten before MuJoCo parses it:

- every collision mesh at an absolute path: ``package://`` URIs against the source's package dirs
  and the URDF's own folder, relative paths against the URDF's folder (the viewer's rules,
  :func:`pinforce.robot.sources.resolve_mesh`); a mesh not found, or of a kind MuJoCo does not
  read (:data:`MESH_SUFFIXES`), is one line naming it and its link;
- visual geometry dropped (MuJoCo cannot read the .dae meshes arms ship with, and collisions
  are what a plant touches with);
- a joint the source locks (the Panda's fingers) fixed at its value: its origin times the
  joint's motion, ``T = T_origin · (R(a, θ), 0)`` for a revolute joint of axis a at θ,
  ``(I, a d)`` for a prismatic one at d, so that MuJoCo has exactly Pinocchio's joints;
- a joint type other than :data:`JOINT_TYPES` is one line;
- MuJoCo's compiler told to keep the paths (``strippath="false"``), fuse fixed links into their
  joint's body (``fusestatic``) and take masses from the ``<inertial>`` elements only
  (``inertiafromgeom="false"``), as Pinocchio reads them.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from pinforce.errors import URDFError
from pinforce.robot.sources import RobotSource, resolve_mesh
from pinforce.robot.urdf import read_urdf

__all__ = ["JOINT_TYPES", "MESH_SUFFIXES", "urdf_for_mujoco"]

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")  # URDF joints the arm may have
MESH_SUFFIXES = (".stl", ".obj", ".msh")  # the mesh files MuJoCo reads without a plug-in


def urdf_for_mujoco(source: RobotSource, text: str | None = None) -> str:
    """The source's URDF (``text``, else its file) as MuJoCo is to read it: collision meshes at
    absolute paths, no visual geometry, locked joints fixed at their value, and the compiler
    options above. :class:`URDFError` of one line for a missing or unreadable mesh, or a joint
    type that is not revolute, continuous, prismatic or fixed."""
    path = Path(source.urdf)
    root = ET.fromstring(read_urdf(path) if text is None else text)
    locked = dict(source.locked_joints)
    for joint in root.iter("joint"):
        kind = joint.get("type")
        if kind is None:  # a <transmission>'s reference to a joint
            continue
        if kind not in JOINT_TYPES:
            raise URDFError(
                f"joint '{joint.get('name')}' of {path} is {kind}; the MuJoCo plant takes "
                f"{', '.join(JOINT_TYPES)} joints"
            )
        if joint.get("name") in locked:
            _fix(joint, locked[str(joint.get("name"))])
    dirs = (*source.package_dirs, str(path.parent))
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
        for mesh in link.iter("mesh"):
            name = mesh.get("filename", "")
            found = resolve_mesh(name, path, dirs)
            if found is None:
                raise URDFError(
                    f"mesh {name} of link '{link.get('name')}' in {path} is not found (package dirs "
                    f"{list(dirs)}); give [robot] package_dirs"
                )
            if found.suffix.lower() not in MESH_SUFFIXES:
                raise URDFError(
                    f"MuJoCo cannot read mesh {found.name} of link '{link.get('name')}' in {path}: it "
                    f"reads {', '.join(MESH_SUFFIXES)} collision meshes; convert it or remove the collision"
                )
            mesh.set("filename", str(found.resolve()))
    for old in root.findall("mujoco"):
        root.remove(old)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(
        extension,
        "compiler",
        strippath="false",
        discardvisual="true",
        fusestatic="true",
        inertiafromgeom="false",
        balanceinertia="false",
        angle="radian",
    )
    return ET.tostring(root, encoding="unicode")


def _fix(joint: ET.Element, value: float) -> None:
    """A revolute or prismatic URDF joint, in place, made fixed at ``value`` [rad or m]."""
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    xyz = np.array([float(x) for x in origin.get("xyz", "0 0 0").split()])
    rpy = np.array([float(x) for x in origin.get("rpy", "0 0 0").split()])
    axis_element = joint.find("axis")
    axis = np.array(
        [
            float(x)
            for x in (axis_element.get("xyz", "1 0 0") if axis_element is not None else "1 0 0").split()
        ]
    )
    axis = axis / np.linalg.norm(axis)
    if joint.get("type") == "prismatic":
        motion = pin.SE3(np.eye(3), axis * value)
    else:
        motion = pin.SE3(pin.AngleAxis(value, axis).matrix(), np.zeros(3))
    placed = pin.SE3(pin.rpy.rpyToMatrix(rpy), xyz) * motion
    origin.set("xyz", " ".join(repr(float(x)) for x in placed.translation))
    origin.set("rpy", " ".join(repr(float(x)) for x in pin.rpy.matrixToRpy(placed.rotation)))
    joint.set("type", "fixed")
