"""A gripper at the end of an arm, found by name, so that ``pinforce inspect`` can lock it and
suggest a tool frame that is not one of its jaws.

A gripper's joints are light and fast: left free they are joints of the task's dynamics that the
law does not need, and the smallest inertia of the chain sets the stable step (the Unitree Z1's
jaw forces dt = 1e-4 s). Locked (``[robot] locked_joints``, ``pin.buildReducedModel``) they are
rigid parts of the last link, as the catalogue holds the Panda's fingers.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinforce.robot.urdf_tree import Joint, Tree

GRIPPER_WORDS = ("gripper", "finger", "jaw", "claw", "knuckle", "thumb", "grasp")


def _named(name: str) -> bool:
    return any(word in name.lower() for word in GRIPPER_WORDS)


def gripper_joints(tree: Tree) -> list[str]:
    """The movable joints of a gripper in a URDF tree (checked: :func:`~pinforce.robot.urdf_tree.check_tree`):
    those whose name, or the name of the link they move or of a joint above them, has one of
    :data:`GRIPPER_WORDS`."""
    parent_joint = {joint.child: joint for joint in tree.joints}
    inside: dict[str, bool] = {}

    def of(joint: Joint) -> bool:
        chain, seen = [], set()
        while joint.name not in inside and joint.name not in seen:  # a loop ends the walk too
            chain.append(joint)
            seen.add(joint.name)
            if _named(joint.name) or _named(joint.child) or joint.parent not in parent_joint:
                break
            joint = parent_joint[joint.parent]
        answer = inside.get(joint.name, _named(joint.name) or _named(joint.child))
        for below in chain:
            inside[below.name] = answer
        return answer

    return [joint.name for joint in tree.joints if of(joint) and joint.type != "fixed"]


def is_gripper_frame(name: str) -> bool:
    """Whether a frame's name is a gripper's (a jaw, a finger): not a tool frame to suggest."""
    return _named(name)


def lock_values(model: pin.Model, names: list[str]) -> tuple[tuple[str, float], ...]:
    """Where to hold each joint of ``names``: 0 [rad or m], or the nearest limit if 0 is outside."""
    values = []
    for name in names:
        i = model.joints[model.getJointId(name)].idx_q
        lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        values.append((name, float(np.clip(0.0, lo, hi)) if lo < hi else 0.0))
    return tuple(values)


def frames_moved_by(model: pin.Model, names: list[str]) -> set[str]:
    """The names of the frames that the joints ``names`` (or joints below them) move."""
    ids = {model.getJointId(name) for name in names}
    below = set(ids)
    for j in range(1, model.njoints):
        if model.parents[j] in below:
            below.add(j)
    return {frame.name for frame in model.frames if frame.parentJoint in below}
