"""Controllers behind one interface (:class:`Controller`)."""

from pinforce.controllers.base import Controller, ControlOutput
from pinforce.controllers.force_position import ForcePositionController, ForcePositionGains
from pinforce.controllers.impedance import ImpedanceController, ImpedanceGains
from pinforce.controllers.nullspace import NullSpacePosture
from pinforce.controllers.robust import RobustTrackingController
from pinforce.controllers.sliding_mode import SlidingModeController, SlidingModeGains

__all__ = [
    "ControlOutput",
    "Controller",
    "ForcePositionController",
    "ForcePositionGains",
    "ImpedanceController",
    "ImpedanceGains",
    "NullSpacePosture",
    "RobustTrackingController",
    "SlidingModeController",
    "SlidingModeGains",
]
