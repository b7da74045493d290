"""Recursive least squares with exponential forgetting, in information form, with confidence bounds.

For the linear model y = Θᵀ φ + noise (y (m,), φ (r,), Θ (r, m)), sample k of weight λ^(N−k):

    R ← λ R + φ φᵀ,   B ← λ B + φ yᵀ,   Θ̂ = R⁻¹ B                    (r, r), (r, m)

which is recursive least squares with forgetting factor λ = exp(−Δt / window)
(Ljung & Söderström 1983), kept in information form because r ≤ 3 here: solving
R Θ = B is as cheap as the covariance update and never winds up while φ = 0.
The residual variance of output i is estimated from the a-priori residuals
ε = y − Θ̂ᵀ φ (before the update, so a change of the parameters shows at once),
counted from the first sample that finds an estimate to predict with:

    S ← λ S + ε²,   Nₑ ← λ Nₑ + 1,   s² = S / Nₑ
    sd(Θ̂[j, i]) = s_i √((R⁻¹)[j, j])

the standard errors of least squares with the effective sample count N = Σ λᵏ.
"""

from __future__ import annotations

import math

import numpy as np

from pinforce.errors import PinforceError

MAX_CONDITION = 1e12  # of R, beyond which the normal equations count as singular


class ForgettingLeastSquares:
    """Θ (r, m) of y = Θᵀ φ from samples (φ, y), each older sample weighted λ per sample."""

    def __init__(self, r: int, m: int, forgetting: float) -> None:
        if not 0.0 < forgetting <= 1.0:
            raise PinforceError(f"forgetting factor must be in (0, 1], got {forgetting}")
        self.forgetting = float(forgetting)
        self.R: np.ndarray = np.zeros((r, r))
        self.B: np.ndarray = np.zeros((r, m))
        self.S: np.ndarray = np.zeros(m)
        self.N = 0.0
        self.N_residuals = 0.0
        self.theta: np.ndarray = np.zeros((r, m))
        self._solved = False

    @classmethod
    def with_window(cls, r: int, m: int, dt: float, window: float) -> ForgettingLeastSquares:
        """λ = exp(−dt / window): samples ``window`` [s] old weigh 1/e."""
        return cls(r, m, math.exp(-dt / window))

    def update(self, phi: np.ndarray, y: np.ndarray, block: int = 0, floor: float = 0.0) -> bool:
        """Add sample (φ (r,), y (m,)); whether it was added.

        With ``floor`` > 0, a sample that would bring :meth:`information` of the first ``block``
        regressors from at least ``floor`` to below it is skipped: forgetting never erases an
        estimate for want of new excitation in some direction (the sample is too poor to learn from).
        """
        lam = self.forgetting
        R = lam * self.R + np.outer(phi, phi)
        N = lam * self.N + 1.0
        if floor > 0.0 and self.information(block) >= floor > _smallest(R, block) / N:
            return False
        if self._solved:
            residual = y - phi.dot(self.theta)
            self.S = lam * self.S + residual * residual
            self.N_residuals = lam * self.N_residuals + 1.0
        self.N, self.R = N, R
        self.B = lam * self.B + np.outer(phi, y)
        self._solved = bool(np.linalg.cond(self.R) < MAX_CONDITION)
        if self._solved:  # else R is singular: keep the last solution
            self.theta = np.linalg.solve(self.R, self.B)
        return True

    @property
    def solved(self) -> bool:
        """Whether Θ̂ solves the current normal equations (R invertible)."""
        return self._solved

    def information(self, block: int) -> float:
        """The smallest eigenvalue of the leading ``block`` x ``block`` block of R / N: the mean
        square of the weakest direction of those regressors (0 before any sample)."""
        return _smallest(self.R, block) / self.N if self.N > 0.0 else 0.0

    def standard_errors(self) -> np.ndarray:
        """sd(Θ̂) (r, m); infinite while R is singular or no residual has been seen."""
        if not (self._solved and self.N_residuals > 0.0):
            return np.full(self.theta.shape, math.inf)
        s2 = self.S / self.N_residuals
        diag = np.clip(np.diag(np.linalg.inv(self.R)), 0.0, None)
        return np.sqrt(np.outer(diag, s2))


def _smallest(R: np.ndarray, block: int) -> float:
    """The smallest eigenvalue of R's leading ``block`` x ``block`` block."""
    return float(np.linalg.eigvalsh(R[:block, :block])[0])
