"""Control: the laws behind one interface (:class:`Controller`), one law per module, their gains,
the Lyapunov function (17) and the uncertainty decorators."""

from pinforce.control.base import (
    CONTROLLERS,
    Controller,
    ControllerDecorator,
    ControlOutput,
    Precondition,
    Term,
)
from pinforce.control.force_position import ForcePositionController, ForcePositionGains
from pinforce.control.gains import RobustGains, condition_10
from pinforce.control.impedance import ImpedanceController, ImpedanceGains
from pinforce.control.lyapunov import Lyapunov
from pinforce.control.nullspace import NullSpacePosture
from pinforce.control.pd import PDController
from pinforce.control.robust import RobustTrackingController
from pinforce.control.sliding_mode import SlidingModeController, SlidingModeGains

__all__ = [
    "CONTROLLERS",
    "ControlOutput",
    "Controller",
    "ControllerDecorator",
    "ForcePositionController",
    "ForcePositionGains",
    "ImpedanceController",
    "ImpedanceGains",
    "Lyapunov",
    "NullSpacePosture",
    "PDController",
    "Precondition",
    "RobustGains",
    "RobustTrackingController",
    "SlidingModeController",
    "SlidingModeGains",
    "Term",
    "condition_10",
]
