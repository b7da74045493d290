"""pinforce: robust position/force tracking control of URDF arms, on Pinocchio.

The paper's law (8) against an environment of unknown stiffness, simulated with
Pinocchio's dynamics. Data flow, one subpackage per stage:

    scenario (TOML, checked) → robot + world (trajectory, environment) + control
    → simulation (closed loop, integrators) → Result → viewing (figures, viewer) / study (sweeps)

Controllers, environments and trajectories are registered types
(:data:`CONTROLLERS`, :data:`ENVIRONMENTS`, :data:`TRAJECTORIES`); a scenario may
also name a class of its own as ``"module:Class"``. Importing pinforce has no side effects.
"""

from pinforce.cli import exit_status, guard
from pinforce.context import ControllerContext, EnvironmentContext, TrajectoryContext
from pinforce.control import (
    CONTROLLERS,
    Controller,
    ControllerDecorator,
    ControlOutput,
    ForcePositionController,
    ForcePositionGains,
    ImpedanceController,
    ImpedanceGains,
    Lyapunov,
    NullSpacePosture,
    PDController,
    Precondition,
    RobustGains,
    RobustTrackingController,
    SlidingModeController,
    SlidingModeGains,
    Term,
    condition_10,
)
from pinforce.errors import (
    FrameNotFound,
    IKNotConverged,
    InvalidGain,
    PinforceError,
    ScenarioError,
    UnknownRobot,
    UnreachableTarget,
    UnstableGains,
    URDFError,
    ViewerError,
)
from pinforce.registry import PluginWarning, Registry
from pinforce.robot import (
    KinematicState,
    Robot,
    RobotSource,
    check_reachable,
    known_arms,
    load_arm,
    load_visual_model,
    solve_position_ik,
)
from pinforce.scenario.build import Setup, build
from pinforce.scenario.load import Scenario, load_scenario
from pinforce.scenario.run import format_summary, run_simulation, write_outputs
from pinforce.schema import Key, Params
from pinforce.simulation import ClosedLoop, Result, simulate, simulate_adaptive
from pinforce.simulation.drift import joint_drift
from pinforce.viewing.viewer import show
from pinforce.world.environments import (
    ENVIRONMENTS,
    CircularWall,
    Environment,
    FreeSpace,
    PaperForceModel,
    PlaneWall,
    Surface,
)
from pinforce.world.trajectories import (
    TRAJECTORIES,
    Circle3D,
    CircleArc,
    FixedPoint,
    Plane,
    RadialOffset,
    Reference,
    Segment,
    Shifted,
    Trajectory,
    plane_basis,
)

__version__ = "0.1.0"


__all__ = [
    "CONTROLLERS",
    "ENVIRONMENTS",
    "TRAJECTORIES",
    "Circle3D",
    "CircleArc",
    "CircularWall",
    "ClosedLoop",
    "ControlOutput",
    "Controller",
    "ControllerContext",
    "ControllerDecorator",
    "Environment",
    "EnvironmentContext",
    "FixedPoint",
    "ForcePositionController",
    "ForcePositionGains",
    "FrameNotFound",
    "FreeSpace",
    "IKNotConverged",
    "ImpedanceController",
    "ImpedanceGains",
    "InvalidGain",
    "Key",
    "KinematicState",
    "Lyapunov",
    "NullSpacePosture",
    "PDController",
    "PaperForceModel",
    "Params",
    "PinforceError",
    "Plane",
    "PlaneWall",
    "PluginWarning",
    "Precondition",
    "RadialOffset",
    "Reference",
    "Registry",
    "Result",
    "Robot",
    "RobotSource",
    "RobustGains",
    "RobustTrackingController",
    "Scenario",
    "ScenarioError",
    "Segment",
    "Setup",
    "Shifted",
    "SlidingModeController",
    "SlidingModeGains",
    "Surface",
    "Term",
    "Trajectory",
    "TrajectoryContext",
    "URDFError",
    "UnknownRobot",
    "UnreachableTarget",
    "UnstableGains",
    "ViewerError",
    "build",
    "check_reachable",
    "condition_10",
    "exit_status",
    "format_summary",
    "guard",
    "joint_drift",
    "known_arms",
    "load_arm",
    "load_scenario",
    "load_visual_model",
    "plane_basis",
    "run_simulation",
    "show",
    "simulate",
    "simulate_adaptive",
    "solve_position_ik",
    "write_outputs",
]
