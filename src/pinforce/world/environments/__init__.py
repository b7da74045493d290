"""Environments behind one interface (:class:`Environment`), one type per module; :data:`KE` and
:data:`DELTA_KE` are the stiffness keys every environment's table declares."""

from pinforce.world.environments.base import DELTA_KE, ENVIRONMENTS, KE, Environment, Surface
from pinforce.world.environments.circular_wall import CircularWall
from pinforce.world.environments.free_space import FreeSpace
from pinforce.world.environments.paper_model import PaperForceModel
from pinforce.world.environments.plane_wall import PlaneWall

__all__ = [
    "DELTA_KE",
    "ENVIRONMENTS",
    "KE",
    "CircularWall",
    "Environment",
    "FreeSpace",
    "PaperForceModel",
    "PlaneWall",
    "Surface",
]
