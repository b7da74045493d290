"""Arms by name: a catalogue of fixed-base arms of example-robot-data, with their
end-effector frame, default task axes, and what pinforce adjusts in each model.

``load_arm("ur5")`` returns a :class:`~pinforce.robot.Robot` built from the
example-robot-data URDF (dynamics only: meshes are not loaded); its ``source``
records the URDF and the package dirs so a viewer can load the meshes with
:func:`load_visual_model`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pinocchio as pin

from pinforce.errors import PinforceError, UnknownRobot, URDFError
from pinforce.robot.build import build_model, visual_geometry
from pinforce.robot.model import Robot
from pinforce.robot.sources import AddedFrame, RobotSource


@dataclass(frozen=True)
class Arm:
    """A catalogue entry: an example-robot-data robot used as an arm.

    Attributes:
        name: the example-robot-data name.
        end_effector: default end-effector frame.
        task_axes: default task axes.
        locked_joints: joints fixed at a value [rad or m] (grippers), removed from the model.
        added_frames: frames pinforce adds (a tip where the URDF has none).
        note: one line for ``pinforce robots``.
        shipped: the URDF in pinforce's own ``robots/`` folder (e.g. ``planar3/planar3.urdf``),
            or "" for an example-robot-data robot.
    """

    name: str
    end_effector: str
    task_axes: str = "xyz"
    locked_joints: tuple[tuple[str, float], ...] = ()
    added_frames: tuple[AddedFrame, ...] = ()
    note: str = ""
    shipped: str = ""


ARMS: dict[str, Arm] = {
    arm.name: arm
    for arm in (
        Arm("ur3", "tool0", note="Universal Robots UR3"),
        Arm("ur5", "tool0", note="Universal Robots UR5"),
        Arm("ur10", "tool0", note="Universal Robots UR10"),
        Arm(
            "panda",
            "panda_hand_tcp",
            locked_joints=(("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0)),
            note="Franka Emika Panda, fingers locked closed",
        ),
        Arm("xarm7", "link_eef", note="UFACTORY xArm 7"),
        Arm(
            "double_pendulum",
            "tip",
            task_axes="yz",
            added_frames=(AddedFrame("tip", "link2", (0.0, 0.0, 0.2)),),
            note="two links in the y-z plane; 'tip' added 0.2 m along link2",
        ),
        Arm(
            "planar3",
            "tip",
            task_axes="xz",
            note="the paper's 3-DOF arm (Section 4), shipped with pinforce (robots/planar3)",
            shipped="planar3/planar3.urdf",
        ),
    )
}


def known_arms() -> list[str]:
    """The names :func:`load_arm` accepts."""
    return sorted(ARMS)


def _example_robot_data_urdf(name: str) -> tuple[Path, tuple[str, ...]]:
    """The URDF path of an example-robot-data robot and its package dirs, without loading meshes."""
    from os.path import join

    from example_robot_data import robots_loader

    loader = robots_loader.ROBOTS[name]
    relative = join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    model_dir = Path(robots_loader.getModelPath(relative))
    return (model_dir / relative).resolve(), (str((model_dir / ".." / "..").resolve()),)


EXAMPLE_ROBOT_DATA = "example-robot-data:"  # [robot] urdf = "example-robot-data:PATH"


def example_robot_data_file(relative: str) -> tuple[Path, tuple[str, ...]] | None:
    """The file ``relative`` (e.g. ``kinova_description/robots/kinova.urdf``) of the installed
    example-robot-data's robots folder and its package dirs, or None if there is no such file
    (or ``relative`` climbs out of the folder)."""
    from example_robot_data import robots_loader

    if Path(relative).is_absolute() or ".." in Path(relative).parts or not relative.strip("/"):
        return None
    try:
        model_dir = Path(robots_loader.getModelPath(relative))
    except OSError:
        return None
    path = (model_dir / relative).resolve()
    return (path, (str((model_dir / ".." / "..").resolve()),)) if path.is_file() else None


def load_arm(
    name: str,
    end_effector: str = "",
    task_axes: str = "",
    locked_joints: Sequence[tuple[str, float]] = (),
) -> Robot:
    """A catalogue arm by name; ``end_effector`` and ``task_axes`` default to the entry's, and
    ``locked_joints`` (name, value [rad or m]) are locked beside the entry's own (a value given
    here for one of those wins).

    Raises :class:`UnknownRobot` listing the known names.
    """
    if name not in ARMS:
        raise UnknownRobot(name, known_arms())
    arm = ARMS[name]
    package_dirs: tuple[str, ...] = ()
    if arm.shipped:
        from pinforce.shipped import robot_file

        urdf, erd_name = robot_file(arm.shipped), ""
    else:
        try:
            urdf, package_dirs = _example_robot_data_urdf(name)
        except Exception as exc:  # example-robot-data raises IOError and friends when files are missing
            raise PinforceError(f"example-robot-data cannot find the files of '{name}': {exc}") from None
        erd_name = name
    extra = dict(locked_joints)
    locked = tuple((j, v) for j, v in arm.locked_joints if j not in extra) + tuple(extra.items())
    source = RobotSource(str(urdf), package_dirs, erd_name, locked, arm.added_frames)
    model = build_model(source)
    return Robot(
        model, end_effector or arm.end_effector, task_axes or arm.task_axes, name=name, source=source
    )


def load_visual_model(robot: Robot) -> pin.GeometryModel:
    """The robot's visual meshes, with ``package://`` URIs resolved against its package dirs.

    Raises :class:`URDFError` if the robot has no source or a mesh cannot be found.
    """
    if robot.source is None:
        raise URDFError(f"robot '{robot.name}' was not built from a URDF file; it has no meshes to load")
    return visual_geometry(robot.source)


def describe_arms() -> list[dict[str, Any]]:
    """One row per catalogue arm: name, degrees of freedom n, end-effector frame, task axes, note."""
    rows = []
    for name in known_arms():
        robot = load_arm(name)
        rows.append(
            {
                "name": name,
                "dof": robot.n,
                "end_effector": robot.end_effector,
                "task_axes": robot.task_axes,
                "note": ARMS[name].note,
            }
        )
    return rows
