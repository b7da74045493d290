"""pinforce: robust position/force tracking control of URDF arms, on Pinocchio.

The paper's law (8) against an environment of unknown stiffness, simulated with
Pinocchio's dynamics. Data flow: scenario → Robot + Trajectory + Controller +
Environment → :func:`simulate` → :class:`Result` → figures, viewer, summary.
"""

from pinforce.assembly import Setup, build
from pinforce.catalog import known_arms, load_arm, load_visual_model
from pinforce.cli import exit_status, guard
from pinforce.controllers import (
    Controller,
    ControlOutput,
    ForcePositionController,
    ForcePositionGains,
    ImpedanceController,
    ImpedanceGains,
    NullSpacePosture,
    RobustTrackingController,
    SlidingModeController,
    SlidingModeGains,
)
from pinforce.drift import joint_drift
from pinforce.environments import CircularWall, Environment, FreeSpace, PaperForceModel, PlaneWall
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
from pinforce.gains import Condition10, RobustGains, condition_10
from pinforce.ik import check_reachable, solve_position_ik
from pinforce.lyapunov import Lyapunov
from pinforce.result import Result
from pinforce.robot import KinematicState, Robot
from pinforce.runner import format_summary, run_simulation, write_outputs
from pinforce.scenario import Scenario, load_scenario
from pinforce.simulation import ClosedLoop, simulate, simulate_adaptive
from pinforce.sources import RobotSource
from pinforce.trajectory import CircleArc, FixedPoint, Reference, Trajectory
from pinforce.trajectory_3d import Circle3D, Segment, plane_basis
from pinforce.viewer import show

__version__ = "0.1.0"

__all__ = [
    "Circle3D",
    "CircleArc",
    "CircularWall",
    "ClosedLoop",
    "Condition10",
    "ControlOutput",
    "Controller",
    "Environment",
    "FixedPoint",
    "ForcePositionController",
    "ForcePositionGains",
    "FrameNotFound",
    "FreeSpace",
    "IKNotConverged",
    "ImpedanceController",
    "ImpedanceGains",
    "InvalidGain",
    "KinematicState",
    "Lyapunov",
    "NullSpacePosture",
    "PaperForceModel",
    "PinforceError",
    "PlaneWall",
    "Reference",
    "Result",
    "Robot",
    "RobotSource",
    "RobustGains",
    "RobustTrackingController",
    "Scenario",
    "ScenarioError",
    "Segment",
    "Setup",
    "SlidingModeController",
    "SlidingModeGains",
    "Trajectory",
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
