"""Controllers behind one interface (:class:`Controller`)."""

from pinforce.controllers.base import Controller, ControlOutput
from pinforce.controllers.robust import RobustTrackingController

__all__ = ["ControlOutput", "Controller", "RobustTrackingController"]
