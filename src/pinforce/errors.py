"""Exceptions of pinforce: one base class, one subclass per kind of bad input.

Every message is one line that says what is wrong and how to fix it; the command
line prints it as is and exits with status 2.
"""

from __future__ import annotations


class PinforceError(Exception):
    """Base class of every error pinforce raises on purpose."""


class URDFError(PinforceError):
    """A URDF file is missing, unreadable or malformed."""


class MJCFError(PinforceError):
    """An MJCF scene is missing, cannot be read by MuJoCo or Pinocchio, or reads differently in each."""


class FrameNotFound(PinforceError):
    """A frame name does not exist in the robot model."""

    def __init__(self, name: str, frames: list[str]) -> None:
        super().__init__(f"frame '{name}' not found; the model's frames are: {', '.join(frames)}")
        self.name = name
        self.frames = frames


class InvalidGain(PinforceError):
    """A gain has the wrong shape, or is not positive (semi)definite where it must be."""


class UnstableGains(PinforceError):
    """The gains break condition (10) and instability was not explicitly allowed."""


class UnstableStep(PinforceError):
    """The time step or the control period is beyond the stable limit of the linearised closed loop,
    and instability was not explicitly allowed."""


class ScenarioError(PinforceError):
    """A scenario file is missing, not valid TOML, or has an unknown or ill-typed key."""


class UnreachableTarget(PinforceError):
    """Inverse kinematics found no configuration that reaches a task-space target."""


class UnknownRobot(PinforceError):
    """A robot name is not in the catalogue of arms (:mod:`pinforce.robot.catalog`)."""

    def __init__(self, name: str, known: list[str]) -> None:
        super().__init__(
            f"unknown robot '{name}'; the robots known by name are: {', '.join(known)} "
            "(or give [robot] urdf = PATH)"
        )
        self.name = name
        self.known = known


class IKNotConverged(PinforceError):
    """Inverse kinematics was still improving when its iteration budget ran out."""


class ViewerError(PinforceError):
    """The Meshcat viewer cannot start or show a run (meshcat missing, port taken, no scene data)."""


class SweepError(PinforceError):
    """A sweep spec is missing, not valid TOML, or has an unknown key, an empty range or a bad value."""


class SupervisorStop(PinforceError):
    """A robot run was stopped by its safety supervisor, or by the robot itself: the arm was brought to
    an orderly stop and left holding; the driver keeps the samples so far, which are written
    (exit status 4)."""

    exit_status = 4
