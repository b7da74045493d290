"""URDF files: checked before Pinocchio sees them, and loaded with one coordinate per joint."""

from __future__ import annotations

import os
import sys
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from pathlib import Path

import pinocchio as pin

from pinforce.errors import URDFError
from pinforce.robot.urdf_physics import check_physics
from pinforce.robot.urdf_tree import MAX_JOINTS, check_tree, read_tree

__all__ = [
    "MAX_JOINTS",
    "check_urdf",
    "check_urdf_text",
    "model_from_urdf",
    "model_from_urdf_text",
    "quiet_stderr",
    "read_urdf",
]


def model_from_urdf(path: str | Path, locked: Collection[str] = ()) -> pin.Model:
    """Pinocchio's model of a URDF file, read once and checked (see :func:`model_from_urdf_text`)."""
    return model_from_urdf_text(read_urdf(path), path, locked)


def read_urdf(path: str | Path) -> str:
    """The text of a URDF file; :class:`URDFError` naming it if there is none or it cannot be read."""
    path = Path(path)
    if not path.is_file():
        raise URDFError(f"URDF file not found: {path}; give the path of an existing .urdf file")
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise URDFError(f"cannot read URDF {path}: {exc}") from None


def model_from_urdf_text(text: str, path: str | Path = "<text>", locked: Collection[str] = ()) -> pin.Model:
    """Pinocchio's model of a URDF, checked first (:func:`check_urdf_text`), each continuous joint
    made a revolute joint without limits.

    Every model pinforce builds comes from here, so that no file reaches Pinocchio unchecked: a
    closed chain or a floating joint that Pinocchio's parser would crash on, or silently change,
    is refused in one line. ``locked`` names the joints the caller will lock (they may mimic).

    Pinocchio gives a continuous joint two coordinates (cos θ, sin θ); as a revolute
    joint it has one, θ, so that q has one coordinate per joint (nq = nv), as the
    integrators, start postures and figures expect. Its effort and velocity limits
    are kept; it has no position limits (:attr:`Robot.position_limits`). Built from the
    text, so that a sweep's task can carry its URDF to a machine without the file.
    Raises :class:`URDFError` naming ``path`` if Pinocchio cannot load it.
    """
    import xml.etree.ElementTree as ET

    check_urdf_text(text, path, locked)
    try:
        with quiet_stderr():  # urdfdom prints its complaints straight to file descriptor 2
            model = pin.buildModelFromXML(text)
        if model.nq == model.nv:
            return model
        root = ET.fromstring(text)
        continuous = [j for j in root.iter("joint") if j.get("type") == "continuous"]
        for joint in continuous:
            joint.set("type", "revolute")
            if joint.find("limit") is None:
                ET.SubElement(joint, "limit")
        with quiet_stderr():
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
def quiet_stderr() -> Iterator[None]:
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
    check_urdf_text(read_urdf(path), path)


def check_urdf_text(text: str, path: Path | str = "<text>", locked: Collection[str] = ()) -> None:
    """Raise :class:`URDFError` naming ``path`` and the problem if the URDF ``text`` cannot describe an arm.

    Checks, before Pinocchio sees it, from the XML alone (no mesh library is imported): well-formed
    XML with a <robot> root, numbers where numbers go, one tree of an arm's joints with at least one
    movable joint and at most :data:`MAX_JOINTS` (:func:`~pinforce.robot.urdf_tree.check_tree`), and
    the physics of :func:`~pinforce.robot.urdf_physics.check_physics`; ``locked`` joints may mimic.
    """
    tree = read_tree(text, path)
    check_tree(tree, path)
    problem = check_physics(tree, locked)
    if problem:
        raise URDFError(f"URDF {path}: {problem}")
