"""Gains of law (8)-(9) as a validated value object, and condition (10)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinforce.control.base import Precondition
from pinforce.errors import InvalidGain
from pinforce.matrices import as_matrix, check_gain, fmt, min_eigenvalue
from pinforce.schema import Key


@dataclass(frozen=True)
class RobustGains:
    """Gains of law (8)-(9), validated at construction.

    Kp, Kv, Lambda: (p, p) symmetric [N/m], [N·s/m], [1/s]; Kv and Lambda positive
    definite, Kp positive semidefinite. K: scalar ≥ 0 [N·s²/m²] (K = 0 removes the
    robust term and leaves the PD law). C: (p,) weights of sigma (9).
    """

    Kp: np.ndarray
    Kv: np.ndarray
    Lambda: np.ndarray
    K: float
    C: np.ndarray

    @classmethod
    def from_values(cls, p: int, Kp: object, Kv: object, Lambda: object, K: object, C: object) -> RobustGains:
        """Build from per-axis lists, scalars or matrices, for a task space of dimension p."""
        c = np.asarray(C, dtype=float)
        if c.ndim == 0:
            c = np.full(p, float(c))
        k = np.asarray(K, dtype=float)
        if k.ndim != 0:
            raise InvalidGain(f"gain K must be a scalar, got shape {k.shape}")
        return cls(
            as_matrix("Kp", Kp, p), as_matrix("Kv", Kv, p), as_matrix("Lambda", Lambda, p), float(k), c
        )

    def __post_init__(self) -> None:
        p = self.Kp.shape[0]
        check_gain("Kp", self.Kp, p, definite=False)
        check_gain("Kv", self.Kv, p, definite=True, note=" (condition (10))")
        check_gain("Lambda", self.Lambda, p, definite=True)
        if self.C.shape != (p,):
            raise InvalidGain(f"gain C has shape {self.C.shape}; expected ({p},), one weight per task axis")
        if not (np.isfinite(self.K) and self.K >= 0.0):
            raise InvalidGain(f"gain K must be a finite scalar >= 0, got {self.K}")

    @property
    def p(self) -> int:
        return int(self.Kp.shape[0])


def stiffness_condition(
    key: str, title: str, K: np.ndarray, label: str, hint: str, *, also: bool = True, more: str = ""
) -> Precondition:
    """That the stiffness K (p, p) [N/m], called ``label`` in messages, be positive definite (and
    ``also`` hold); the margin is its smallest eigenvalue, ``more`` adds to the detail."""
    eig = np.linalg.eigvalsh(0.5 * (K + K.T))
    margin = float(eig.min())
    return Precondition(
        key=key,
        title=title,
        holds=bool(margin > 0.0 and also),
        margin=margin,
        eigenvalues=eig,
        detail=f"eigenvalues of {label} = {fmt(eig)} (margin {margin:.6g} N/m){more}",
        hint=hint,
    )


def condition_10(Kp: np.ndarray, Kv: np.ndarray, Ke: np.ndarray, delta_Ke: np.ndarray) -> Precondition:
    """Condition (10): ΔKe − Kp + Ke < 0 (i.e. K1 = Kp − Ke − ΔKe positive definite) and Kv > 0.

    The margin is the smallest eigenvalue of K1 [N/m].
    """
    kv_min = min_eigenvalue(Kv)
    return stiffness_condition(
        "condition_10",
        "condition (10)",
        Kp - Ke - delta_Ke,
        "Kp - Ke - dKe",
        "raise Kp",
        also=kv_min > 0.0,
        more=f", smallest eigenvalue of Kv = {kv_min:.6g}",
    )


STIFFNESS_MAX = 1e9  # [N/m], beyond any arm's task stiffness or any contact's
DAMPING_MAX = 1e7  # [N·s/m]

KP = Key("Kp", "gain", unit="N/m", doc="task-space stiffness", minimum=0.0, maximum=STIFFNESS_MAX)
KV = Key(
    "Kv", "gain", unit="N·s/m", doc="task-space damping", minimum=0.0, exclusive=True, maximum=DAMPING_MAX
)
LAMBDA = Key(
    "Lambda",
    "gain",
    unit="1/s",
    doc="Λ of the sliding variable (9)",
    minimum=0.0,
    exclusive=True,
    maximum=1e6,
)
