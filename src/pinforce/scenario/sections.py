"""The scenario's fixed tables, [robot] and [simulation], declared key by key.

The [trajectory], [controller] and [environment] tables belong to their types
(each type's ``KEYS``); [controller.nullspace] to :mod:`pinforce.control.nullspace`
and [uncertainty] to :mod:`pinforce.control.uncertainty`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from pinforce.errors import PinforceError, ScenarioError
from pinforce.robot import payload
from pinforce.schema import Key, Params, check_table
from pinforce.simulation.integrators import INTEGRATORS

ROBOT = (
    Key(
        "urdf",
        "string",
        "",
        doc='a URDF file: relative to the scenario, "example-robot-data:PATH" or "package://PKG/PATH"; '
        "or give name or mjcf",
    ),
    Key(
        "name",
        "string",
        "",
        doc="an arm of the catalogue: planar3 or one of example-robot-data (see `pinforce robots`)",
    ),
    Key(
        "mjcf",
        "string",
        "",
        doc="a MuJoCo scene (.xml, relative to the scenario): its arm, checked equal in Pinocchio and MuJoCo",
    ),
    Key("end_effector", "string", "", doc="the frame whose position is X; required with urdf or mjcf"),
    Key("task_axes", "string", "", doc='world axes of the task space, e.g. "xz"; "xyz" by default with urdf'),
    Key(
        "rotation_axes",
        "string",
        "",
        doc='world axes of the tool\'s rotation the task holds too: "xyz" for the pose; "" for position only',
    ),
    Key(
        "start_posture",
        "vector",
        [],
        "rad",
        "seed of the inverse kinematics of the start; zeros if empty",
        minimum=-1e4,
        maximum=1e4,
    ),
    Key("package_dirs", "strings", [], doc="extra folders for package:// meshes"),
    Key(
        "ik_max_iterations",
        "integer",
        500,
        doc="iteration budget of the inverse kinematics",
        minimum=1,
        maximum=1000000,
    ),
)


# The [robot] table's own table: joint names are the URDF's, so its keys cannot be declared one by one.
LOCKED_JOINTS_DOC = (
    "[robot.locked_joints] {joint name = value} [rad or m]: joints held at a value and taken out of the "
    "model, e.g. a gripper's (`pinforce inspect` writes them)"
)


def check_robot(table: Mapping[str, Any]) -> Params:
    """The [robot] table checked: the keys of :data:`ROBOT`, ``locked_joints`` as a tuple of
    (joint name, value [rad or m]) pairs, and [robot.payload] (:mod:`pinforce.robot.payload`)."""
    params = check_table(ROBOT, table, "robot", subtables=("locked_joints", "payload"))
    load = table.get("payload", {})
    if not isinstance(load, dict):
        raise ScenarioError(
            f"robot.payload must be a table [robot.payload] (mass, com, inertia); got {load!r}"
        )
    load_params = check_table(payload.KEYS, load, "robot.payload")
    if load_params.mass > 0.0:
        try:
            payload.inertia_matrix(load_params.inertia)
        except PinforceError as exc:
            raise ScenarioError(str(exc)) from None
    locked = table.get("locked_joints", {})
    if not isinstance(locked, dict):
        raise ScenarioError(
            f"robot.locked_joints must be a table {{joint name = value}}, e.g. {{jointGripper = 0.0}}; "
            f"got {locked!r}"
        )
    pairs = []
    for name, value in locked.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ScenarioError(f"robot.locked_joints.{name} must be a number [rad or m], got {value!r}")
        if abs(value) > 1e4:
            raise ScenarioError(f"robot.locked_joints.{name} must be within [-10000, 10000], got {value:g}")
        pairs.append((name, float(value)))
    return Params({**params, "locked_joints": tuple(pairs), "payload": load_params})


SIMULATION = (
    Key(
        "duration",
        "number",
        1.5,
        "s",
        "simulated time, whole steps of dt",
        minimum=0.0,
        exclusive=True,
        maximum=1e5,
    ),
    Key("dt", "number", 5e-4, "s", "integration step", minimum=1e-7, maximum=0.1),
    Key("integrator", "string", "rk4", doc="fixed-step integrator", choices=INTEGRATORS),
    Key(
        "control_period",
        "number",
        0.0,
        "s",
        "zero-order hold of the law, a multiple of dt; 0: continuous",
        minimum=0.0,
        maximum=1.0,
    ),
    Key(
        "max_joint_speed",
        "number",
        100.0,
        "rad/s",
        "a joint faster than this counts as divergence",
        minimum=0.0,
        exclusive=True,
        maximum=1e4,
    ),
    Key(
        "memory_budget_gib",
        "number",
        2.0,
        "GiB",
        "largest memory the recorded arrays may take; a longer run is refused up front",
        minimum=0.0,
        exclusive=True,
        maximum=1024.0,
    ),
    Key("allow_unstable", "bool", False, doc="run even if the law's stability preconditions are broken"),
)
