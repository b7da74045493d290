"""pinforce: robust position/force tracking control of URDF arms, on Pinocchio.

The paper's law (8) against an environment of unknown stiffness, simulated with
Pinocchio's dynamics. Data flow, one subpackage per stage:

    scenario (TOML, checked) → robot + world (trajectory, environment) + control
    → simulation (closed loop, integrators) → Result → viewing (figures, viewer) / study (sweeps)

Controllers, environments and trajectories are registered types
(:data:`CONTROLLERS`, :data:`ENVIRONMENTS`, :data:`TRAJECTORIES`); a scenario may
also name a class of its own as ``"module:Class"``. Importing pinforce has no side effects.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# The public API, name by name, imported on first use (PEP 562): `import pinforce` stays cheap,
# so that the command line handles Ctrl-C before anything heavy is imported.
SUBPACKAGES = ("cli", "control", "robot", "scenario", "simulation", "study", "viewing", "world")
_EXPORTS = {
    "build": "pinforce.scenario.build",
    "check_reachable": "pinforce.robot",
    "Circle3D": "pinforce.world.trajectories",
    "CircleArc": "pinforce.world.trajectories",
    "CircularWall": "pinforce.world.environments",
    "ClosedLoop": "pinforce.simulation",
    "condition_10": "pinforce.control",
    "Controller": "pinforce.control",
    "ControllerContext": "pinforce.context",
    "ControllerDecorator": "pinforce.control",
    "CONTROLLERS": "pinforce.control",
    "DELTA_KE": "pinforce.world.environments.base",
    "ControlOutput": "pinforce.control",
    "Environment": "pinforce.world.environments",
    "EnvironmentContext": "pinforce.context",
    "ENVIRONMENTS": "pinforce.world.environments",
    "exit_status": "pinforce.cli",
    "FixedPoint": "pinforce.world.trajectories",
    "ForcePositionController": "pinforce.control",
    "ForcePositionGains": "pinforce.control",
    "format_summary": "pinforce.scenario.run",
    "FrameNotFound": "pinforce.errors",
    "FreeSpace": "pinforce.world.environments",
    "guard": "pinforce.cli",
    "IKNotConverged": "pinforce.errors",
    "ImpedanceController": "pinforce.control",
    "ImpedanceGains": "pinforce.control",
    "InvalidGain": "pinforce.errors",
    "joint_drift": "pinforce.simulation.drift",
    "KE": "pinforce.world.environments.base",
    "tool_rotation": "pinforce.simulation.drift",
    "Key": "pinforce.schema",
    "KinematicState": "pinforce.robot",
    "known_arms": "pinforce.robot",
    "load_arm": "pinforce.robot",
    "load_scenario": "pinforce.scenario.load",
    "load_visual_model": "pinforce.robot",
    "Lyapunov": "pinforce.control",
    "NullSpacePosture": "pinforce.control",
    "PaperForceModel": "pinforce.world.environments",
    "Params": "pinforce.schema",
    "PDController": "pinforce.control",
    "PinforceError": "pinforce.errors",
    "Plane": "pinforce.world.trajectories",
    "plane_basis": "pinforce.world.trajectories",
    "PlaneWall": "pinforce.world.environments",
    "PluginWarning": "pinforce.registry",
    "Precondition": "pinforce.control",
    "RadialOffset": "pinforce.world.trajectories",
    "Reference": "pinforce.world.trajectories",
    "Registry": "pinforce.registry",
    "Result": "pinforce.simulation",
    "Robot": "pinforce.robot",
    "RunFolder": "pinforce.scenario.folder",
    "RobotSource": "pinforce.robot",
    "RobustGains": "pinforce.control",
    "RobustTrackingController": "pinforce.control",
    "run_simulation": "pinforce.scenario.run",
    "Scenario": "pinforce.scenario.load",
    "ScenarioError": "pinforce.errors",
    "Segment": "pinforce.world.trajectories",
    "Setup": "pinforce.scenario.build",
    "Shifted": "pinforce.world.trajectories",
    "show": "pinforce.viewing.viewer",
    "simulate": "pinforce.simulation",
    "simulate_adaptive": "pinforce.simulation",
    "SlidingModeController": "pinforce.control",
    "SlidingModeGains": "pinforce.control",
    "solve_position_ik": "pinforce.robot",
    "Surface": "pinforce.world.environments",
    "Term": "pinforce.control",
    "TRAJECTORIES": "pinforce.world.trajectories",
    "Trajectory": "pinforce.world.trajectories",
    "TrajectoryContext": "pinforce.context",
    "UnknownRobot": "pinforce.errors",
    "UnreachableTarget": "pinforce.errors",
    "UnstableGains": "pinforce.errors",
    "URDFError": "pinforce.errors",
    "ViewerError": "pinforce.errors",
    "write_outputs": "pinforce.scenario.run",
}

if TYPE_CHECKING:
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
    from pinforce.scenario.folder import RunFolder
    from pinforce.scenario.load import Scenario, load_scenario
    from pinforce.scenario.run import format_summary, run_simulation, write_outputs
    from pinforce.schema import Key, Params
    from pinforce.simulation import ClosedLoop, Result, simulate, simulate_adaptive
    from pinforce.simulation.drift import joint_drift, tool_rotation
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
    from pinforce.world.environments.base import DELTA_KE, KE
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


def __getattr__(name: str) -> Any:
    if name in SUBPACKAGES:
        return importlib.import_module(f"pinforce.{name}")
    if name not in _EXPORTS:
        raise AttributeError(f"module 'pinforce' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


__all__ = [
    "CONTROLLERS",
    "DELTA_KE",
    "ENVIRONMENTS",
    "KE",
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
    "RunFolder",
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
    "tool_rotation",
    "write_outputs",
]
