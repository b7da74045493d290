"""The recorder of a run: preallocated arrays that one sample per step is written into."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinforce.control.base import Term
from pinforce.control.lyapunov import Lyapunov
from pinforce.robot.model import Robot
from pinforce.simulation.loop import Evaluation
from pinforce.simulation.result import ARRAYS, Result
from pinforce.world.trajectories.base import Samples


class Recorder:
    """Arrays for ``samples`` samples of the run's state, reference, command, force, the
    controller's ``terms`` and, if a Lyapunov function is given, V (17).

    ``reference``, if given, is the run's times (samples,) [s] and its reference
    sampled at them (:meth:`Trajectory.sample_many`): the recorder then keeps those
    arrays instead of writing t, Xd and Ẋd at every sample.
    """

    def __init__(
        self,
        samples: int,
        robot: Robot,
        terms: tuple[Term, ...],
        lyapunov: Lyapunov | None = None,
        reference: tuple[np.ndarray, Samples] | None = None,
    ) -> None:
        n, p = robot.n, robot.p
        self.count = 0
        self.robot = robot
        self.lyapunov = lyapunov
        self.q, self.v, self.U = (np.zeros((samples, n)) for _ in range(3))
        self.X, self.Xdot, self.F = (np.zeros((samples, p)) for _ in range(3))
        self._writes_reference = reference is None
        if reference is None:
            self.t = np.zeros(samples)
            self.Xd, self.Xd_dot = np.zeros((samples, p)), np.zeros((samples, p))
        else:
            self.t, grid = reference[0], reference[1]
            self.Xd, self.Xd_dot = grid.Xd, grid.Xd_dot
        shapes = {"n": (samples, n), "p": (samples, p), "task": (samples, robot.task_dim), "1": (samples,)}
        self.term_names = tuple(term.name for term in terms)
        self.terms = tuple(np.zeros(shapes[term.size]) for term in terms)
        # a pose task's R_d per sample, for its orientation error (computed once, in result)
        self.R_d = None if not robot.r else np.zeros((samples, 3, 3)) if reference is None else grid.R_d
        self.V = np.full(samples, np.nan) if lyapunov is not None else None
        self.T = np.zeros(samples) if lyapunov is not None else None  # ½ q̇ᵀ M q̇ [J], for V
        self._energy = robot.last_kinetic_energy

    def record(self, t: float, q: np.ndarray, v: np.ndarray, ev: Evaluation) -> None:
        """Write sample k: row writes into the preallocated arrays, nothing allocated.

        ``ev`` must be the robot's last evaluation, at (q, v): T of V (17) is read from
        what its dynamics left (:meth:`Robot.last_kinetic_energy`).
        """
        if self._writes_reference:
            k = self.count
            self.t[k] = t
            self.Xd[k], self.Xd_dot[k] = ev.ref.Xd, ev.ref.Xd_dot
            if self.R_d is not None:
                self.R_d[k] = ev.ref.R_d
        self.write(q, v, ev)

    def write(self, q: np.ndarray, v: np.ndarray, ev: Evaluation) -> None:
        """:meth:`record` without t and the reference, for a recorder given them ahead."""
        k = self.count
        state, control = ev.state, ev.control
        self.q[k], self.v[k] = q, v
        self.X[k], self.Xdot[k] = state.X, state.Xdot
        self.U[k] = control.U
        self.F[k] = ev.F
        for array, value in zip(self.terms, control.terms, strict=True):
            array[k] = value
        if self.T is not None:
            self.T[k] = self._energy()
        self.count = k + 1

    def fill(
        self,
        count: int,
        q: np.ndarray,
        v: np.ndarray,
        X: np.ndarray,
        Xdot: np.ndarray,
        U: np.ndarray,
        F: np.ndarray,
        terms: list[np.ndarray],
        T: np.ndarray,
    ) -> None:
        """The first ``count`` samples at once, of a run computed elsewhere (the compiled backend):
        arrays (count, ·), each term's as its :attr:`terms` are, T (count,) [J]."""
        for name, array in zip(("q", "v", "X", "Xdot", "U", "F"), (q, v, X, Xdot, U, F), strict=True):
            getattr(self, name)[:count] = array
        for mine, array in zip(self.terms, terms, strict=True):
            mine[:count] = array.reshape(mine[:count].shape)
        if self.T is not None:
            self.T[:count] = T
        self.count = count

    def result(self, dt: float, integrator: str, status: str, message: str, wall: float) -> Result:
        """The samples so far; V (17) = T + ½ Yᵀ K1 Y over all of them at once."""
        k = self.count
        arrays = {name: getattr(self, name)[:k] for name in ARRAYS}
        if not self._writes_reference:  # the sampled reference is read-only and shared: the result's own
            arrays["Xd"], arrays["Xd_dot"] = arrays["Xd"].copy(), arrays["Xd_dot"].copy()
        terms = {name: array[:k] for name, array in zip(self.term_names, self.terms, strict=True)}
        rotation = None
        if self.R_d is not None:  # log(R_d Rᵀ) of each sample, R from its q
            R = self.robot.orientations(arrays["q"])
            errors = [pin.log3(R_d.dot(Rk.T)) for R_d, Rk in zip(self.R_d[:k], R, strict=True)]
            rotation = np.reshape(errors, (k, 3))
        V = None
        if self.V is not None and self.T is not None and self.lyapunov is not None:
            Y = arrays["X"] - arrays["Xd"]
            if rotation is not None:
                Y = np.hstack((Y, -rotation[:, self.robot.rotation_rows]))
            self.V[:k] = self.lyapunov.values(self.T[:k], Y)
            V = self.V[:k]
        return Result(
            **arrays,
            dt=dt,
            integrator=integrator,
            terms=terms,
            V=V,
            orientation_error=rotation,
            status=status,
            message=message,
            wall_time_s=wall,
        )
