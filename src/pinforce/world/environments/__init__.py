"""Environments behind one interface (:class:`Environment`), one type per module."""

from pinforce.world.environments.base import ENVIRONMENTS, Environment, Surface
from pinforce.world.environments.circular_wall import CircularWall
from pinforce.world.environments.free_space import FreeSpace
from pinforce.world.environments.paper_model import PaperForceModel
from pinforce.world.environments.plane_wall import PlaneWall

__all__ = [
    "ENVIRONMENTS",
    "CircularWall",
    "Environment",
    "FreeSpace",
    "PaperForceModel",
    "PlaneWall",
    "Surface",
]
