"""The recorder of a run: preallocated arrays that one sample per step is written into."""

from __future__ import annotations

import numpy as np

from pinforce.control.base import Term
from pinforce.control.lyapunov import Lyapunov
from pinforce.robot.model import Robot
from pinforce.simulation.loop import Evaluation
from pinforce.simulation.result import ARRAYS, Result


class Recorder:
    """Arrays for ``samples`` samples of the run's state, reference, command, force, the
    controller's ``terms`` and, if a Lyapunov function is given, V (17)."""

    def __init__(
        self, samples: int, robot: Robot, terms: tuple[Term, ...], lyapunov: Lyapunov | None = None
    ) -> None:
        n, p = robot.n, robot.p
        self.count = 0
        self.robot = robot
        self.lyapunov = lyapunov
        self.t = np.zeros(samples)
        self.q, self.v, self.U = (np.zeros((samples, n)) for _ in range(3))
        self.X, self.Xdot, self.Xd, self.Xd_dot, self.F = (np.zeros((samples, p)) for _ in range(5))
        shapes = {"n": (samples, n), "p": (samples, p), "1": (samples,)}
        self.term_names = tuple(term.name for term in terms)
        self.terms = tuple(np.zeros(shapes[term.size]) for term in terms)
        self.V = np.full(samples, np.nan) if lyapunov is not None else None

    def record(self, t: float, q: np.ndarray, v: np.ndarray, ev: Evaluation) -> None:
        """Write sample k (row writes into the preallocated arrays, nothing allocated but V's Y)."""
        k = self.count
        state, ref, control = ev.state, ev.ref, ev.control
        self.t[k] = t
        self.q[k], self.v[k] = q, v
        self.X[k], self.Xdot[k] = state.X, state.Xdot
        self.Xd[k], self.Xd_dot[k] = ref.Xd, ref.Xd_dot
        self.U[k] = control.U
        self.F[k] = ev.F
        for array, value in zip(self.terms, control.terms, strict=True):
            array[k] = value
        if self.V is not None:  # V (17), once per step
            self.V[k] = self.lyapunov.value(self.robot.kinetic_energy(q, v), state.X - ref.Xd)  # type: ignore[union-attr]
        self.count = k + 1

    def result(self, dt: float, integrator: str, status: str, message: str, wall: float) -> Result:
        k = self.count
        arrays = {name: getattr(self, name)[:k] for name in ARRAYS}
        terms = {name: array[:k] for name, array in zip(self.term_names, self.terms, strict=True)}
        V = self.V[:k] if self.V is not None else None
        return Result(
            **arrays,
            dt=dt,
            integrator=integrator,
            terms=terms,
            V=V,
            status=status,
            message=message,
            wall_time_s=wall,
        )
