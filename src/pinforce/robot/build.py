"""The Pinocchio model of a :class:`~pinforce.robot.sources.RobotSource`: its URDF read once and
checked (:func:`~pinforce.robot.urdf.model_from_urdf_text`), or its MJCF scene read and checked
equal to MuJoCo's reading (:func:`~pinforce.robot.mjcf.model_from_mjcf`), then the added frames, then the
locked joints (``pin.buildReducedModel``, as the catalogue locks the Panda's fingers and
``[robot] locked_joints`` locks a gripper); and the visual meshes of the same model.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinforce.errors import URDFError
from pinforce.robot.mjcf import model_from_mjcf
from pinforce.robot.sources import RobotSource
from pinforce.robot.urdf import model_from_urdf_text, quiet_stderr, read_urdf


def build_model(source: RobotSource, text: str | None = None) -> pin.Model:
    """The model of a source: URDF (``text`` if given, else the file read once) or MJCF scene, then
    added frames, then locked joints. Raises :class:`URDFError` (:class:`~pinforce.errors.MJCFError`)
    naming the file and what is wrong."""
    model = full_model(source, text)
    for frame in source.added_frames:
        if not model.existFrame(frame.parent):
            raise URDFError(f"cannot add frame '{frame.name}': no frame '{frame.parent}' in {source.file}")
        parent = model.frames[model.getFrameId(frame.parent)]
        placement = parent.placement * pin.SE3(np.eye(3), np.array(frame.offset, dtype=float))
        model.addFrame(pin.Frame(frame.name, parent.parentJoint, placement, pin.FrameType.OP_FRAME))
    if source.locked_joints:
        model = pin.buildReducedModel(model, lock_ids(model, source), locked_posture(model, source))
    return model


def full_model(source: RobotSource, text: str | None = None) -> pin.Model:
    """The model of the source's file (URDF ``text`` if given), before frames are added and joints
    locked."""
    if source.mjcf:
        return model_from_mjcf(source.mjcf)
    text = read_urdf(source.urdf) if text is None else text
    return model_from_urdf_text(text, source.urdf, [name for name, _ in source.locked_joints])


def lock_ids(model: pin.Model, source: RobotSource) -> list[int]:
    """The ids of the source's locked joints in ``model``; :class:`URDFError` naming a joint it lacks
    and the movable joints it has."""
    ids = []
    for name, _value in source.locked_joints:
        if not model.existJointName(name):
            raise URDFError(
                f"cannot lock joint '{name}': {source.file} has no such movable joint; it has "
                f"{', '.join(list(model.names)[1:])}"
            )
        ids.append(model.getJointId(name))
    return ids


def locked_posture(model: pin.Model, source: RobotSource) -> np.ndarray:
    """The configuration (nq,) that locking holds: each locked joint at its value [rad or m], the
    others at neutral; :class:`URDFError` if a value is outside the joint's limits."""
    q = pin.neutral(model)
    for name, value in source.locked_joints:
        joint = model.joints[model.getJointId(name)]
        lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
        if lo < hi and not lo <= value <= hi:
            raise URDFError(
                f"cannot lock joint '{name}' at {value:g}: its limits in {source.file} are [{lo:g}, {hi:g}]"
            )
        q[joint.idx_q] = value
    return q


def visual_geometry(source: RobotSource) -> pin.GeometryModel:
    """The visual meshes of a source, for the model :func:`build_model` gives (same locked joints).

    Pinocchio reads the file itself for the meshes (relative mesh paths resolve against its folder),
    on the model of the checked text."""
    full = full_model(source)
    try:
        if source.mjcf:
            with quiet_stderr():
                geometry = pin.buildGeomFromMJCF(full, source.mjcf, pin.GeometryType.VISUAL)
        else:
            geometry = pin.buildGeomFromUrdf(
                full, source.urdf, pin.GeometryType.VISUAL, package_dirs=list(source.package_dirs)
            )
    except Exception as exc:
        raise URDFError(
            f"cannot load the meshes of {source.file} with package dirs {list(source.package_dirs)}: {exc}"
        ) from None
    if source.locked_joints:
        _model, geometry = pin.buildReducedModel(
            full, geometry, lock_ids(full, source), locked_posture(full, source)
        )
    return geometry
