"""A URDF as MuJoCo is to read it, for the MuJoCo model of the arm (:mod:`pinforce.plants.mujoco_build`).

The text is rewritten before MuJoCo parses it:

- every collision mesh at an absolute path: ``package://`` URIs against the source's package dirs
  and the URDF's own folder, relative paths against the URDF's folder (the viewer's rules,
  :func:`pinforce.robot.sources.resolve_mesh`); a mesh not found, or of a kind MuJoCo does not
  read (:data:`MESH_SUFFIXES`), is one line naming it and its link;
- visual geometry dropped (MuJoCo cannot read the .dae meshes arms ship with, and collisions
  are what a plant touches with);
- a joint type other than :data:`JOINT_TYPES` is one line;
- MuJoCo's compiler told to keep the paths (``strippath="false"``), fuse fixed links into their
  joint's body (``fusestatic``) and take masses from the ``<inertial>`` elements only
  (``inertiafromgeom="false"``), as Pinocchio reads them.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from pinforce.errors import URDFError
from pinforce.robot.sources import RobotSource, resolve_mesh
from pinforce.robot.urdf import read_urdf

__all__ = ["JOINT_TYPES", "MESH_SUFFIXES", "urdf_for_mujoco"]

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")  # URDF joints the arm may have
MESH_SUFFIXES = (".stl", ".obj", ".msh")  # the mesh files MuJoCo reads without a plug-in


def urdf_for_mujoco(source: RobotSource, text: str | None = None) -> str:
    """The source's URDF (``text``, else its file) as MuJoCo is to read it: collision meshes at
    absolute paths, no visual geometry, and the compiler options above. :class:`URDFError` of
    one line for a missing or unreadable mesh, or a joint type that is not revolute, continuous,
    prismatic or fixed. (Locked joints are locked on the parsed model:
    :func:`pinforce.plants.mujoco_build.arm_spec`.)"""
    path = Path(source.urdf)
    root = ET.fromstring(read_urdf(path) if text is None else text)
    for joint in root.iter("joint"):
        kind = joint.get("type")
        if kind is None:  # a <transmission>'s reference to a joint
            continue
        if kind not in JOINT_TYPES:
            raise URDFError(
                f"joint '{joint.get('name')}' of {path} is {kind}; the MuJoCo plant takes "
                f"{', '.join(JOINT_TYPES)} joints"
            )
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
