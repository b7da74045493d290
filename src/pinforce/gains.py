"""Gains of law (8)-(9) as a validated value object, and condition (10)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from pinforce.errors import InvalidGain


def as_matrix(name: str, value: object, p: int) -> np.ndarray:
    """A (p, p) matrix from a per-axis list (its diagonal), a scalar (times I) or a matrix.

    Raises :class:`InvalidGain` naming the gain and the expected shape.
    """
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return float(a) * np.eye(p)
    if a.shape == (p,):
        return np.diag(a)
    if a.shape == (p, p):
        return a.copy()
    raise InvalidGain(
        f"gain {name} has shape {a.shape}; expected {p} diagonal entries, a {p}x{p} matrix or a scalar"
    )


def _check_symmetric(name: str, A: np.ndarray) -> None:
    if not np.allclose(A, A.T, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(A).max()))):
        raise InvalidGain(f"gain {name} must be symmetric, got {A.tolist()}")


def min_eigenvalue(A: np.ndarray) -> float:
    """Smallest eigenvalue of the symmetric part of A."""
    return float(np.linalg.eigvalsh(0.5 * (A + A.T)).min())


def check_gain(name: str, A: np.ndarray, p: int, definite: bool, note: str = "") -> None:
    """Raise :class:`InvalidGain` unless A is a finite symmetric (p, p) matrix, positive
    definite if ``definite`` else positive semidefinite; ``note`` follows the kind in the message."""
    if A.shape != (p, p):
        raise InvalidGain(f"gain {name} has shape {A.shape}; expected ({p}, {p})")
    if not np.all(np.isfinite(A)):
        raise InvalidGain(f"gain {name} has non-finite entries: {A.tolist()}")
    _check_symmetric(name, A)
    low = min_eigenvalue(A)
    if low < 0.0 or (definite and low == 0.0):
        kind = "positive definite" if definite else "positive semidefinite"
        raise InvalidGain(
            f"gain {name} must be {kind}{note}; its eigenvalues are {_fmt(np.linalg.eigvalsh(A))}"
        )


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


class Condition10(NamedTuple):
    """Outcome of condition (10): Kp − Ke − ΔKe > 0 and Kv > 0."""

    holds: bool
    margin: float  # smallest eigenvalue of K1 = Kp − Ke − ΔKe [N/m]
    eigenvalues: np.ndarray  # eigenvalues of K1, ascending [N/m]
    kv_min: float  # smallest eigenvalue of Kv [N·s/m]

    def describe(self) -> str:
        """One line for messages and logs."""
        verdict = "holds" if self.holds else "is broken"
        return (
            f"condition (10) {verdict}: eigenvalues of Kp - Ke - dKe = {_fmt(self.eigenvalues)} "
            f"(margin {self.margin:.6g} N/m), smallest eigenvalue of Kv = {self.kv_min:.6g}"
        )


def condition_10(Kp: np.ndarray, Kv: np.ndarray, Ke: np.ndarray, delta_Ke: np.ndarray) -> Condition10:
    """Condition (10): ΔKe − Kp + Ke < 0 (i.e. K1 = Kp − Ke − ΔKe positive definite) and Kv > 0."""
    K1 = Kp - Ke - delta_Ke
    eig = np.linalg.eigvalsh(0.5 * (K1 + K1.T))
    kv_min = min_eigenvalue(Kv)
    return Condition10(bool(eig.min() > 0.0 and kv_min > 0.0), float(eig.min()), eig, kv_min)


def _fmt(values: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in np.asarray(values)) + "]"
