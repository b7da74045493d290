"""Environments behind one interface (:class:`Environment`)."""

from pinforce.environments.base import Environment, FreeSpace
from pinforce.environments.circular_wall import CircularWall
from pinforce.environments.paper_model import PaperForceModel
from pinforce.environments.plane_wall import PlaneWall

__all__ = ["CircularWall", "Environment", "FreeSpace", "PaperForceModel", "PlaneWall"]
