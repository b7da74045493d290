"""Trajectories behind one interface (:class:`Trajectory`), one type per module."""

from pinforce.world.trajectories.base import (
    TRAJECTORIES,
    Plane,
    Reference,
    Samples,
    Trajectory,
    paper_time_law,
)
from pinforce.world.trajectories.circle import CircleArc
from pinforce.world.trajectories.circle3d import Circle3D, plane_basis
from pinforce.world.trajectories.offsets import RadialOffset, Shifted
from pinforce.world.trajectories.point import FixedPoint
from pinforce.world.trajectories.segment import Segment

__all__ = [
    "TRAJECTORIES",
    "Circle3D",
    "CircleArc",
    "FixedPoint",
    "Plane",
    "RadialOffset",
    "Reference",
    "Samples",
    "Segment",
    "Shifted",
    "Trajectory",
    "paper_time_law",
    "plane_basis",
]
