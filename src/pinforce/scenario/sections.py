"""The scenario's fixed tables, [robot] and [simulation], declared key by key.

The [trajectory], [controller] and [environment] tables belong to their types
(each type's ``KEYS``); [controller.nullspace] to :mod:`pinforce.control.nullspace`
and [uncertainty] to :mod:`pinforce.control.uncertainty`.
"""

from __future__ import annotations

from pinforce.schema import Key
from pinforce.simulation.integrators import INTEGRATORS

ROBOT = (
    Key("urdf", "string", "", doc="a URDF file (relative to the scenario); or give name"),
    Key("name", "string", "", doc="an arm of example-robot-data (see `pinforce robots`)"),
    Key("end_effector", "string", "", doc="the frame whose position is X; required with urdf"),
    Key("task_axes", "string", "", doc='world axes of the task space, e.g. "xz"; "xyz" by default with urdf'),
    Key("start_posture", "vector", [], "rad", "seed of the inverse kinematics of the start; zeros if empty"),
    Key("package_dirs", "strings", [], doc="extra folders for package:// meshes"),
    Key("ik_max_iterations", "integer", 500, doc="iteration budget of the inverse kinematics", minimum=1),
)

SIMULATION = (
    Key("duration", "number", 1.5, "s", "simulated time, whole steps of dt", minimum=0.0, exclusive=True),
    Key("dt", "number", 5e-4, "s", "integration step", minimum=0.0, exclusive=True),
    Key("integrator", "string", "rk4", doc="fixed-step integrator", choices=INTEGRATORS),
    Key(
        "control_period",
        "number",
        0.0,
        "s",
        "zero-order hold of the law, a multiple of dt; 0: continuous",
        minimum=0.0,
    ),
    Key(
        "max_joint_speed",
        "number",
        100.0,
        "rad/s",
        "a joint faster than this counts as divergence",
        minimum=0.0,
        exclusive=True,
    ),
    Key("allow_unstable", "bool", False, doc="run even if the law's stability preconditions are broken"),
)
