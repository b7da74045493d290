"""Controllers behind one interface (:class:`Controller`)."""

from pinforce.controllers.base import ControlOutput, Controller
from pinforce.controllers.robust import RobustTrackingController

__all__ = ["ControlOutput", "Controller", "RobustTrackingController"]
