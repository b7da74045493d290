"""Gain and stiffness matrices from TOML values, and their checks."""

from __future__ import annotations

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
    if not np.allclose(A, A.T, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(A).max()))):
        raise InvalidGain(f"gain {name} must be symmetric, got {A.tolist()}")
    low = min_eigenvalue(A)
    if low < 0.0 or (definite and low == 0.0):
        kind = "positive definite" if definite else "positive semidefinite"
        raise InvalidGain(
            f"gain {name} must be {kind}{note}; its eigenvalues are {fmt(np.linalg.eigvalsh(A))}"
        )


def fmt(values: np.ndarray) -> str:
    """Numbers as "[a, b, ...]" with 6 significant digits."""
    return "[" + ", ".join(f"{x:.6g}" for x in np.asarray(values)) + "]"
