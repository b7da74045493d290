"""The trajectory interface: ``sample(t) -> Reference(Xd, Ẋd, Ẍd)``, and its registry.

A trajectory type declares the keys of its ``[trajectory]`` table (``KEYS``), a
``title``, and ``from_params(params, context)``; it registers itself with
``@TRAJECTORIES.register("name")``. Walls and figures ask it what it lies on
(:meth:`Trajectory.circle`, :meth:`Trajectory.plane`), never which type it is.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from functools import partial
from itertools import repeat
from typing import TYPE_CHECKING, ClassVar, NamedTuple

import numpy as np

from pinforce.errors import PinforceError
from pinforce.registry import Registry
from pinforce.schema import Key, Params

if TYPE_CHECKING:
    from pinforce.context import TrajectoryContext


class Reference(NamedTuple):
    """One sample of the desired motion; a pose task's also has the tool's orientation."""

    Xd: np.ndarray  # (p,) [m]
    Xd_dot: np.ndarray  # (p,) [m/s]
    Xd_ddot: np.ndarray  # (p,) [m/s²]
    R_d: np.ndarray | None = None  # (3, 3), world ← tool
    omega_d: np.ndarray | None = None  # (3,) [rad/s], world frame
    omega_d_dot: np.ndarray | None = None  # (3,) [rad/s²], world frame


class Samples(NamedTuple):
    """Samples of the desired motion at N times, read-only arrays (N, p): what
    :meth:`Trajectory.sample_many` returns and the loop reads one row of per evaluation."""

    Xd: np.ndarray  # (N, p) [m]
    Xd_dot: np.ndarray  # (N, p) [m/s]
    Xd_ddot: np.ndarray  # (N, p) [m/s²]
    R_d: np.ndarray | None = None  # (N, 3, 3)
    omega_d: np.ndarray | None = None  # (N, 3) [rad/s]
    omega_d_dot: np.ndarray | None = None  # (N, 3) [rad/s²]

    @classmethod
    def of(cls, Xd: np.ndarray, Xd_dot: np.ndarray, Xd_ddot: np.ndarray, n: int) -> Samples:
        """From arrays that broadcast to (n, p), made contiguous and read-only."""
        arrays = []
        for a in (Xd, Xd_dot, Xd_ddot):
            own = np.empty((n, np.shape(a)[-1]))
            own[...] = a  # broadcast and copied in one pass (a quarter of broadcast_to's cost)
            own.flags.writeable = False
            arrays.append(own)
        return cls(*arrays)

    def references(self) -> Iterator[Reference]:
        """The samples in order, each as :meth:`at` gives it, made as the loop takes them: the
        rows and tuples are built by C iterators (two thirds of :meth:`at`'s cost per sample)."""
        rows = self.Xd, self.Xd_dot, self.Xd_ddot
        if self.R_d is None:
            return map(_reference, zip(*rows, repeat(None), repeat(None), repeat(None), strict=False))
        assert self.omega_d is not None and self.omega_d_dot is not None
        return map(_reference, zip(*rows, self.R_d, self.omega_d, self.omega_d_dot, strict=True))

    def at(self, k: int) -> Reference:
        """Sample k as a :class:`Reference` (views of the rows; built from a tuple, without the
        NamedTuple's Python-level ``__new__``: half the cost)."""
        if self.R_d is None:
            return tuple.__new__(Reference, (self.Xd[k], self.Xd_dot[k], self.Xd_ddot[k], None, None, None))
        assert self.omega_d is not None and self.omega_d_dot is not None
        return tuple.__new__(
            Reference,
            (self.Xd[k], self.Xd_dot[k], self.Xd_ddot[k], self.R_d[k], self.omega_d[k], self.omega_d_dot[k]),
        )


_reference = partial(tuple.__new__, Reference)  # a Reference from a tuple of its six fields


class Plane(NamedTuple):
    """A plane of R³: a point of it and a right-handed orthonormal frame (u, w, n), n its normal."""

    origin: np.ndarray  # (3,) [m]
    u: np.ndarray  # (3,)
    w: np.ndarray  # (3,)
    n: np.ndarray  # (3,)


class Trajectory(ABC):
    """A desired task-space motion Xd(t) with its first two derivatives.

    ``duration`` [s] is the time of the motion; after it the reference is held.
    """

    KEYS: ClassVar[tuple[Key, ...]] = ()
    title: ClassVar[str] = "trajectory"
    type_name: ClassVar[str] = ""  # set by the registry
    duration: float = 0.0

    @classmethod
    def from_params(cls, params: Params, context: TrajectoryContext) -> Trajectory:
        """Build from the checked table; every registered type defines it."""
        raise NotImplementedError(f"{cls.__name__} does not define from_params")

    @classmethod
    def check_params(cls, params: Params) -> None:
        """Checks across keys of the table, at load time (raise ScenarioError); none by default."""

    @property
    @abstractmethod
    def p(self) -> int:
        """Task-space dimension."""

    @abstractmethod
    def sample(self, t: float) -> Reference:
        """Xd, Ẋd, Ẍd at time t [s]; a function of t alone (the loop samples the whole run's
        times at once, :meth:`sample_many`, and reads one row per evaluation)."""

    def sample_many(self, t: np.ndarray) -> Samples:
        """The samples at the times t (N,) [s]: one :meth:`sample` per time, unless a type
        computes them with array operations (the built-in types do)."""
        refs = [self.sample(float(x)) for x in t]
        n, p = len(refs), self.p
        Xd, Xd_dot, Xd_ddot = (np.array([r[i] for r in refs], dtype=float).reshape(n, p) for i in range(3))
        return Samples.of(Xd, Xd_dot, Xd_ddot, n)

    @property
    def time_law(self) -> Law:
        """The time law of its motion, which a turn of the tool's orientation follows: the type's
        own (``_time_law``) or the paper's cubic."""
        law: Law = getattr(self, "_time_law", paper_time_law)
        return law

    def _one(self, t: float) -> Reference:
        """:meth:`sample` through :meth:`sample_many`, for the types that vectorise it."""
        return self.sample_many(np.array([float(t)])).at(0)

    def circle(self) -> tuple[np.ndarray, float] | None:
        """The circle the path lies on, (centre (p,) [m], radius [m]), if it lies on one."""
        return None

    def plane(self) -> Plane | None:
        """The plane of R³ the path lies in, if it lies in one (p = 3)."""
        return None


TRAJECTORIES: Registry[Trajectory] = Registry(
    "trajectory", Trajectory, "pinforce.trajectories", "pinforce.world.trajectories"
)

DURATION = Key(
    "duration",
    "number",
    1.0,
    "s",
    "time of the motion, rest to rest",
    minimum=0.0,
    exclusive=True,
    maximum=1e5,
)
START_ANGLE = Key(
    "start_angle_deg",
    "number",
    0.0,
    "deg",
    "angle of the first point on the circle",
    minimum=-3600.0,
    maximum=3600.0,
)
SWEEP = Key(
    "sweep_deg",
    "number",
    180.0,
    "deg",
    "angle swept (180: the paper's half circle)",
    minimum=-36000.0,
    maximum=36000.0,
)


def check_dimension(kind: str, need: int, context: TrajectoryContext, hint: str = "") -> None:
    """Raise :class:`PinforceError` unless the robot's task space has ``need`` axes."""
    robot = context.robot
    if robot.p != need:
        raise PinforceError(
            f"a {kind} trajectory needs a {need}-axis task space, but task_axes is '{robot.task_axes}'{hint}"
        )


Law = Callable[[np.ndarray | float, float, float], tuple[np.ndarray, np.ndarray, np.ndarray]]


def paper_time_law(
    t: np.ndarray | float, duration: float, sweep: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The paper's time law, scaled: s(t) = sweep (3τ² − 2τ³), τ = t / duration, at times t (N,) [s].

    With sweep = π and duration = 1 s this is Section 4's s(t) = 3πt² − 2πt³;
    rest to rest (ṡ(0) = ṡ(T) = 0); held at s = sweep for t > T and at 0 for t < 0.
    Returns (s, ṡ, s̈) in [rad], [rad/s], [rad/s²].
    """
    t = np.asarray(t, dtype=float)
    tau = np.minimum(np.maximum(t / duration, 0.0), 1.0)  # clipped, at half np.clip's cost
    tau2 = tau * tau
    s = sweep * (3.0 * tau2 - 2.0 * tau2 * tau)
    s_dot = sweep * (6.0 * tau - 6.0 * tau2) / duration
    s_ddot = np.where((t > 0.0) & (t < duration), sweep * (6.0 - 12.0 * tau) / duration**2, 0.0)
    return s, s_dot, s_ddot


def quintic_time_law(
    t: np.ndarray | float, duration: float, sweep: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The minimum-jerk time law: s(t) = sweep (10τ³ − 15τ⁴ + 6τ⁵), τ = t / duration.

    Rest to rest like :func:`paper_time_law`, and also with s̈(0) = s̈(T) = 0, so the
    reference's acceleration, hence the torque, does not jump at the start and end of
    the motion. Returns (s, ṡ, s̈) at times t (N,).
    """
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    s = sweep * tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    s_dot = sweep * 30.0 * tau**2 * (1.0 - tau) ** 2 / duration
    s_ddot = sweep * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / duration**2
    return s, s_dot, s_ddot


TIME_LAWS = {"cubic": paper_time_law, "quintic": quintic_time_law}


def time_law_of(name: str) -> Law:
    """The time law called ``name`` (:data:`TIME_LAWS`)."""
    if name not in TIME_LAWS:
        raise PinforceError(f"unknown time law '{name}'; choose one of {', '.join(TIME_LAWS)}")
    return TIME_LAWS[name]


TIME_LAW = Key(
    "time_law",
    "string",
    "cubic",
    doc="cubic: the paper's 3τ² − 2τ³; quintic: minimum jerk",
    choices=tuple(TIME_LAWS),
)


def check_circle(radius: float, duration: float) -> None:
    """Raise :class:`PinforceError` unless radius [m] and duration [s] are positive."""
    if not radius > 0.0:
        raise PinforceError(f"circle radius must be positive, got {radius}")
    if not duration > 0.0:
        raise PinforceError(f"trajectory duration must be positive, got {duration}")
