"""pinforce: robust position/force tracking control of URDF arms, on Pinocchio.

The paper's law (8) against an environment of unknown stiffness, simulated with
Pinocchio's dynamics. Data flow: scenario → Robot + Trajectory + Controller +
Environment → :func:`simulate` → :class:`Result` → figures, viewer, summary.
"""

from pinforce.cli import exit_status, guard
from pinforce.controllers import (
    Controller,
    ControlOutput,
    ForcePositionController,
    ForcePositionGains,
    ImpedanceController,
    ImpedanceGains,
    RobustTrackingController,
    SlidingModeController,
    SlidingModeGains,
)
from pinforce.environments import CircularWall, Environment, FreeSpace, PaperForceModel
from pinforce.errors import (
    FrameNotFound,
    InvalidGain,
    PinforceError,
    ScenarioError,
    UnreachableTarget,
    UnstableGains,
    URDFError,
    ViewerError,
)
from pinforce.gains import Condition10, RobustGains, condition_10
from pinforce.ik import solve_position_ik
from pinforce.lyapunov import Lyapunov
from pinforce.result import Result
from pinforce.robot import KinematicState, Robot
from pinforce.runner import format_summary, run_simulation, write_outputs
from pinforce.scenario import Scenario, Setup, build, load_scenario
from pinforce.simulation import ClosedLoop, simulate, simulate_adaptive
from pinforce.trajectory import CircleArc, FixedPoint, Reference, Trajectory
from pinforce.viewer import show

__version__ = "0.1.0"

__all__ = [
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
    "ImpedanceController",
    "ImpedanceGains",
    "InvalidGain",
    "KinematicState",
    "Lyapunov",
    "PaperForceModel",
    "PinforceError",
    "Reference",
    "Result",
    "Robot",
    "RobustGains",
    "RobustTrackingController",
    "Scenario",
    "ScenarioError",
    "Setup",
    "SlidingModeController",
    "SlidingModeGains",
    "Trajectory",
    "URDFError",
    "UnreachableTarget",
    "UnstableGains",
    "ViewerError",
    "build",
    "condition_10",
    "exit_status",
    "format_summary",
    "guard",
    "load_scenario",
    "run_simulation",
    "show",
    "simulate",
    "simulate_adaptive",
    "solve_position_ik",
    "write_outputs",
]
