"""The margin of condition (10) with the estimated stiffness, and its lower confidence bound.

Condition (10) asks K1 = Kp − Ke − ΔKe to be positive definite. With the estimate
K̂e of Ke + ΔKe (:mod:`~pinforce.monitoring.estimators`), of standard error s in the
Frobenius norm,

    m̂ = λ_min(Kp − K̂e)              the estimated margin [N/m]
    m̲ = m̂ − z s                     its lower confidence bound

since |λ_min(A + E) − λ_min(A)| ≤ ‖E‖₂ ≤ ‖E‖_F for symmetric A, E (Weyl). z is
``monitor.confidence`` (3 by default: about 99.7 % if the errors were Gaussian).
The true margin, λ_min(Kp − Ke − ΔKe) with the stiffness the simulation knows at
that instant, is recorded beside them, never used.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from pinforce.control.base import Term
from pinforce.matrices import min_eigenvalue
from pinforce.monitoring.estimators import StiffnessEstimate

TERMS = (
    Term("margin_hat", "N/m", "λ_min(Kp − K̂e), the margin of (10) with the estimate", "1"),
    Term("margin_low", "N/m", "its lower confidence bound λ_min(Kp − K̂e) − z sd", "1"),
    Term("margin_true", "N/m", "λ_min(Kp − Ke − ΔKe) with the true stiffness, for comparison", "1"),
)


class Margin(NamedTuple):
    """The margins of (10) at one instant [N/m]; NaN where there is no estimate."""

    estimated: float
    lower: float
    true: float


def margin_of(Kp: np.ndarray, estimate: StiffnessEstimate | None, K_true: np.ndarray, z: float) -> Margin:
    """m̂, m̲ and the true margin for the stiffness gain Kp (p, p) [N/m] (see the module)."""
    true = min_eigenvalue(Kp - K_true)
    if estimate is None:
        return Margin(math.nan, math.nan, true)
    estimated = min_eigenvalue(Kp - estimate.K)
    return Margin(estimated, estimated - z * estimate.sd, true)
