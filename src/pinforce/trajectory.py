"""Desired task-space trajectories: ``sample(t) -> Reference(Xd, Ẋd, Ẍd)``."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np

from pinforce.errors import PinforceError


class Reference(NamedTuple):
    """One sample of the desired motion."""

    Xd: np.ndarray  # (p,) [m]
    Xd_dot: np.ndarray  # (p,) [m/s]
    Xd_ddot: np.ndarray  # (p,) [m/s²]


class Trajectory(ABC):
    """A desired task-space motion Xd(t) with its first two derivatives."""

    @property
    @abstractmethod
    def p(self) -> int:
        """Task-space dimension."""

    @abstractmethod
    def sample(self, t: float) -> Reference:
        """Xd, Ẋd, Ẍd at time t [s]; a function of t alone (the loop reuses a sample at the same t)."""


def paper_time_law(t: float, duration: float, sweep: float) -> tuple[float, float, float]:
    """The paper's time law, scaled: s(t) = sweep (3τ² − 2τ³), τ = t / duration.

    With sweep = π and duration = 1 s this is Section 4's s(t) = 3πt² − 2πt³;
    rest to rest (ṡ(0) = ṡ(T) = 0); held at s = sweep for t > T and at 0 for t < 0.
    Returns (s, ṡ, s̈) in [rad], [rad/s], [rad/s²].
    """
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    if t >= duration:
        return sweep, 0.0, 0.0
    tau = t / duration
    s = sweep * (3.0 * tau**2 - 2.0 * tau**3)
    s_dot = sweep * (6.0 * tau - 6.0 * tau**2) / duration
    s_ddot = sweep * (6.0 - 12.0 * tau) / duration**2
    return s, s_dot, s_ddot


def check_circle(radius: float, duration: float) -> None:
    """Raise :class:`PinforceError` unless radius [m] and duration [s] are positive."""
    if not radius > 0.0:
        raise PinforceError(f"circle radius must be positive, got {radius}")
    if not duration > 0.0:
        raise PinforceError(f"trajectory duration must be positive, got {duration}")


class CircleArc(Trajectory):
    """An arc of a circle in a task plane, traversed with the paper's time law.

    Xd = c + r (cos(θ0 + s), sin(θ0 + s)) in the task axes (p = 2); Section 4 is
    c = 0, r = 0.76 m, θ0 = 0, sweep = π, duration = 1 s.

    Args:
        center: circle centre c, shape (2,) [m].
        radius: r [m] > 0.
        start_angle: θ0 [rad], measured from the first task axis towards the second.
        sweep: total angle swept [rad] (π for the paper's half circle).
        duration: time T of the motion [s] > 0.
    """

    def __init__(
        self,
        center: np.ndarray | list[float] = (0.0, 0.0),  # type: ignore[assignment]
        radius: float = 0.76,
        start_angle: float = 0.0,
        sweep: float = math.pi,
        duration: float = 1.0,
    ) -> None:
        center = np.asarray(center, dtype=float)
        if center.shape != (2,):
            raise PinforceError(f"circle centre must have 2 coordinates, got shape {center.shape}")
        check_circle(radius, duration)
        self.center = center
        self.radius = float(radius)
        self.start_angle = float(start_angle)
        self.sweep = float(sweep)
        self.duration = float(duration)

    @property
    def p(self) -> int:
        return 2

    def sample(self, t: float) -> Reference:
        """Xd = c + r u(φ), Ẋd = r ṡ u'(φ), Ẍd = r s̈ u'(φ) − r ṡ² u(φ), φ = θ0 + s(t)."""
        s, s_dot, s_ddot = paper_time_law(t, self.duration, self.sweep)
        phi = self.start_angle + s
        c, si = math.cos(phi), math.sin(phi)
        r = self.radius
        return Reference(
            Xd=np.array([self.center[0] + r * c, self.center[1] + r * si]),
            Xd_dot=np.array([-r * s_dot * si, r * s_dot * c]),
            Xd_ddot=np.array([-r * s_ddot * si - r * s_dot**2 * c, r * s_ddot * c - r * s_dot**2 * si]),
        )


class FixedPoint(Trajectory):
    """A constant target Xd (regulation), Ẋd = Ẍd = 0: the setting of the proof (17)-(24)."""

    def __init__(self, Xd: np.ndarray | list[float]) -> None:
        self.Xd = np.asarray(Xd, dtype=float).copy()
        self._zero = np.zeros_like(self.Xd)

    @property
    def p(self) -> int:
        return len(self.Xd)

    def sample(self, t: float) -> Reference:
        return Reference(self.Xd, self._zero, self._zero)
