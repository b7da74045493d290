"""Online estimators of the environment's stiffness, from the measured force and motion, and their registry.

An estimator type declares a ``title``, its ``TERMS`` (recorded per control instant),
``from_params(params, context)`` (``params``: the checked [monitor] table) and
:meth:`Estimator.applies_to` (for ``estimator = "auto"``), and registers itself with
``@ESTIMATORS.register("name")``, or is named ``"module:Class"`` in the scenario.
Its terms follow one convention, which the figure reads: ``<x>_hat``, ``<x>_sd`` and
``<x>_true`` are an estimate, its standard error and the truth the simulation knows.

The estimators see what the law sees, the *measured* state (through the noise and
delay of [uncertainty]), and a force sensor (:class:`~pinforce.monitoring.monitor.ForceSensor`):
the force at the arm's true state, plus Gaussian noise ``noise_F``, delayed as the state is.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

import numpy as np

from pinforce.control.base import Term
from pinforce.monitoring.rls import ForgettingLeastSquares
from pinforce.registry import Registry
from pinforce.robot.model import KinematicState
from pinforce.schema import Params
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference

if TYPE_CHECKING:
    from pinforce.context import ControllerContext

NAN = math.nan


class StiffnessEstimate(NamedTuple):
    """K̂e (p, p) [N/m], the environment's whole stiffness Ke + ΔKe as estimated, and ``sd`` [N/m],
    the standard error of K̂e in the Frobenius norm (a bound on that of its eigenvalues)."""

    K: np.ndarray
    sd: float


class Estimator(ABC):
    """Estimates the environment's stiffness from one measurement per control instant."""

    title: ClassVar[str] = "estimator"
    TERMS: ClassVar[tuple[Term, ...]] = ()
    type_name: ClassVar[str] = ""  # set by the registry

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext, dt: float) -> Estimator:
        """Build from the checked [monitor] table; ``dt`` [s] is the control period."""
        raise NotImplementedError(f"{cls.__name__} does not define from_params")

    @classmethod
    def applies_to(cls, environment: Environment) -> bool:
        """Whether ``estimator = "auto"`` picks this type for ``environment``."""
        return False

    @abstractmethod
    def update(self, state: KinematicState, ref: Reference, F: np.ndarray) -> StiffnessEstimate | None:
        """Add the measurement (state, reference, force F (p,) [N]); the estimate, or None while the
        excitation is too poor (before contact, or while nothing moves)."""

    @abstractmethod
    def values(self) -> tuple[Any, ...]:
        """The values of :attr:`TERMS` after the last update."""


ESTIMATORS: Registry[Estimator] = Registry("estimator", Estimator, "pinforce.estimators")


def _excited(ls: ForgettingLeastSquares, block: int, min_excitation: float) -> tuple[bool, float]:
    """Whether the weakest direction of the first ``block`` regressors has an rms of at least
    ``min_excitation`` and the estimate has standard errors, and that rms."""
    rms = math.sqrt(max(ls.information(block), 0.0))
    return bool(rms >= min_excitation and np.all(np.isfinite(ls.standard_errors()[:block]))), rms


@ESTIMATORS.register("normal")
class NormalStiffness(Estimator):
    """A wall's normal stiffness k and damping b, along the contact normal n (into the solid):

        nᵀF = k δ + b δ̇,   δ the penetration [m], δ̇ = nᵀẊ its rate [m/s]

    fitted by least squares with forgetting (:mod:`~pinforce.monitoring.rls`) on the
    samples in contact (δ > 0). The stiffness matrix it reports is the nominal Ke with
    its normal part replaced by the estimate, K̂e = Ke + (k̂ − nᵀKe n) n nᵀ, at the last
    contact normal. No estimate before contact, or while the rms penetration over the
    window stays below ``min_excitation`` (then samples that would bring it below are
    skipped); b̂ is NaN while the rms of δ̇ times the window
    stays below it (the penetration has not changed by that much).
    """

    title = "normal stiffness and damping of a wall"
    TERMS = (
        Term("k_hat", "N/m", "estimated normal stiffness k̂", "1"),
        Term("k_sd", "N/m", "standard error of k̂", "1"),
        Term("k_true", "N/m", "nᵀ(Ke + ΔKe)n, known to the simulation only", "1"),
        Term("b_hat", "N·s/m", "estimated normal damping b̂", "1"),
        Term("b_sd", "N·s/m", "standard error of b̂", "1"),
        Term("excitation", "m", "rms penetration over the window", "1"),
    )

    def __init__(self, environment: Environment, dt: float, window: float, min_excitation: float) -> None:
        self.environment = environment
        self.min_excitation = float(min_excitation)
        self.window = float(window)
        self.ls = ForgettingLeastSquares.with_window(2, 1, dt, window)
        self._values: tuple[float, ...] = (NAN, NAN, NAN, NAN, NAN, 0.0)
        self._estimate: StiffnessEstimate | None = None

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext, dt: float) -> NormalStiffness:
        return cls(context.environment, dt, params.window, params.min_excitation)

    @classmethod
    def applies_to(cls, environment: Environment) -> bool:
        return environment.normal(np.zeros(environment.p)) is not None

    def update(self, state: KinematicState, ref: Reference, F: np.ndarray) -> StiffnessEstimate | None:
        env = self.environment
        depth = env.penetration(state.X[None])
        outward = env.normal(state.X)
        if depth is None or outward is None or depth[0] <= 0.0:
            return self._estimate  # out of contact: nothing to learn, keep what was learnt
        n = -outward  # into the solid: the direction the tool pushes and penetrates
        phi = np.array([depth[0], float(n.dot(state.Xdot))])
        self.ls.update(phi, np.array([float(n.dot(F))]), 1, self.min_excitation**2)
        excited, rms = _excited(self.ls, 1, self.min_excitation)
        k_true = float(n.dot(env.stiffness_at(state.X, ref)).dot(n))
        if not excited:
            self._values = (NAN, NAN, k_true, NAN, NAN, rms)
            self._estimate = None
            return None
        (k, b), (k_sd, b_sd) = self.ls.theta[:, 0], self.ls.standard_errors()[:, 0]
        rate_rms = math.sqrt(self.ls.R[1, 1] / self.ls.N)  # [m/s]
        damping_excited = rate_rms * self.window >= self.min_excitation and math.isfinite(b_sd)
        self._values = (k, k_sd, k_true, b if damping_excited else NAN, b_sd, rms)
        K = env.Ke + (k - float(n.dot(env.Ke).dot(n))) * np.outer(n, n)
        self._estimate = StiffnessEstimate(K, float(k_sd))
        return self._estimate

    def values(self) -> tuple[float, ...]:
        return self._values


@ESTIMATORS.register("matrix")
class MatrixStiffness(Estimator):
    """The p x p stiffness of force model (7), F = (Ke + ΔKe)(Xd − X), fitted row by row:

        F = K̂ φ,   φ = Xd − X (p,) [m]

    by least squares with forgetting (:mod:`~pinforce.monitoring.rls`) on every sample.
    No estimate while the weakest direction of φ has an rms over the window below
    ``min_excitation`` (at rest on the reference, nothing is learnt); once it has one,
    a sample that would bring the excitation below that is skipped. The recorded
    terms are K̂'s diagonal; the margin uses the whole symmetric part.
    """

    title = "stiffness matrix of force model (7)"
    TERMS = (
        Term("Ke_hat", "N/m", "diagonal of the estimated stiffness K̂", "p"),
        Term("Ke_sd", "N/m", "standard errors of K̂'s diagonal", "p"),
        Term("Ke_true", "N/m", "diagonal of Ke + ΔKe, known to the simulation only", "p"),
        Term("excitation", "m", "rms of Xd − X in its weakest direction over the window", "1"),
    )

    def __init__(self, environment: Environment, dt: float, window: float, min_excitation: float) -> None:
        p = environment.p
        self.environment = environment
        self.min_excitation = float(min_excitation)
        self.ls = ForgettingLeastSquares.with_window(p, p, dt, window)
        self._values: tuple[Any, ...] = (np.full(p, NAN), np.full(p, NAN), np.full(p, NAN), 0.0)

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext, dt: float) -> MatrixStiffness:
        return cls(context.environment, dt, params.window, params.min_excitation)

    @classmethod
    def applies_to(cls, environment: Environment) -> bool:
        return environment.normal(np.zeros(environment.p)) is None

    def update(self, state: KinematicState, ref: Reference, F: np.ndarray) -> StiffnessEstimate | None:
        p = self.environment.p
        self.ls.update(ref.Xd - state.X, F, p, self.min_excitation**2)
        excited, rms = _excited(self.ls, p, self.min_excitation)
        truth = np.diag(self.environment.stiffness_at(state.X, ref)).copy()
        if not excited:
            self._values = (np.full(p, NAN), np.full(p, NAN), truth, rms)
            return None
        K = self.ls.theta.T  # row i: F_i = K[i] · φ
        sd = self.ls.standard_errors().T
        self._values = (np.diag(K).copy(), np.diag(sd).copy(), truth, rms)
        return StiffnessEstimate(0.5 * (K + K.T), float(np.sqrt(np.sum(sd**2))))

    def values(self) -> tuple[Any, ...]:
        return self._values


def choose(name: str, environment: Environment, search: Sequence[Path]) -> type[Estimator]:
    """The estimator type ``name`` names; for ``"auto"``, the first registered one that applies."""
    if name != "auto":
        return ESTIMATORS.get(name, search=search)
    for _, cls in ESTIMATORS:
        if cls.applies_to(environment):
            return cls
    return MatrixStiffness
