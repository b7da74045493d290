"""The robot model: a URDF arm in Pinocchio, where it comes from, the catalogue of arms by name,
and inverse kinematics."""

from pinforce.robot.catalog import known_arms, load_arm, load_visual_model
from pinforce.robot.ik import solve_position_ik
from pinforce.robot.model import KinematicState, Robot
from pinforce.robot.reach import check_reachable
from pinforce.robot.sources import RobotSource

__all__ = [
    "KinematicState",
    "Robot",
    "RobotSource",
    "check_reachable",
    "known_arms",
    "load_arm",
    "load_visual_model",
    "solve_position_ik",
]
