"""The operations a law, an environment or a wrapper is written with, on numpy arrays and CasADi symbols.

A type's formula is written once, with numpy's operators (``@``, ``+``, ``*``, ``.T``,
slicing, ``abs``) and the functions of this module, so that the same text computes a
command on numbers (the Python path) and builds its expression on CasADi symbols (the
compiled backend, :mod:`pinforce.compiled.traced`). Each function tests whether an
operand is a symbol and calls numpy or CasADi:

- vectors are (k,) arrays on numbers and (k, 1) columns on symbols: ``dot``,
  ``concatenate``, ``shift`` and ``zeros_like`` hide the difference; ``@`` of a matrix and a vector
  needs nothing, but on numbers ``mul(A, x)`` and ``mul_t(A, x)`` (Aᵀ x) cost half of it;
- a branch on a value is ``where(condition, a, b)``: on numbers it picks one, on
  symbols it is CasADi's ``if_else``; an ``if`` on a symbol fails (CasADi cannot tell
  its truth), which is how a type that is not written this way is found;
- a scalar result stays a number on numbers (``float``-like) and is a 1 × 1 symbol.

Why a namespace of our own, not CasADi's numpy mode or the array API: numpy mode is a
global switch of the CasADi module that every user of it in the process sees, it
keeps vectors as columns so that ``np.dot`` of two fails, and on numbers it changes
nothing, so shapes differ between the two engines silently; CasADi implements no
array API. Sixteen functions, each a type test and one call, cost the Python path
less than a written-out copy costs its readers (docs/performance.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

Value = Any  # a numpy array or float, or a CasADi SX/MX/DM expression

_SYMBOLIC = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*values: Value) -> bool:
    """Whether any of the values is a CasADi expression (a loop: a third of ``any``'s cost)."""
    for v in values:
        if isinstance(v, _SYMBOLIC):
            return True
    return False


def dot(a: Value, b: Value) -> Value:
    """aᵀ b of two vectors (k,): a float on numbers, a 1 × 1 expression on symbols."""
    if type(a) is np.ndarray and type(b) is np.ndarray:
        return a.dot(b)
    return ca.dot(_column(a), _column(b))


def mul(A: Value, B: Value) -> Value:
    """The matrix product A B (``@``): ``A.dot(B)`` on numbers, where on arrays of a few entries
    ``@`` costs twice as much (its ufunc dispatch), ``@`` on symbols."""
    if type(A) is np.ndarray and type(B) is np.ndarray:
        return A.dot(B)
    return _column(A) @ _column(B)


def mul_t(A: Value, b: Value) -> Value:
    """Aᵀ b of a matrix A (k, m) and a vector b (k,), e.g. Jᵀ F: ``b.dot(A)`` on numbers (no
    transposed view, no ``@``), ``Aᵀ @ b`` on symbols."""
    if type(A) is np.ndarray and type(b) is np.ndarray:
        return b.dot(A)
    return _column(A).T @ _column(b)


def norm(a: Value) -> Value:
    """|a|, the Euclidean norm of a vector."""
    if is_symbolic(a):
        return ca.norm_2(_column(a))
    return math.sqrt(a.dot(a))


def sqrt(x: Value) -> Value:
    """√x: on a number, ``math.sqrt`` (a tenth of numpy's cost on a scalar); elementwise on arrays."""
    if isinstance(x, np.ndarray):
        return np.sqrt(x)
    return ca.sqrt(x) if isinstance(x, _SYMBOLIC) else math.sqrt(x)


def sign(x: Value) -> Value:
    return ca.sign(x) if is_symbolic(x) else np.sign(x)


def maximum(a: Value, b: Value) -> Value:
    """The elementwise larger of a and b."""
    return ca.fmax(a, b) if is_symbolic(a, b) else np.maximum(a, b)


def clip(x: Value, low: Value, high: Value) -> Value:
    """x clipped to [low, high], elementwise."""
    if is_symbolic(x, low, high):
        return ca.fmin(ca.fmax(x, low), high)
    return np.clip(x, low, high)


def where(condition: Value, a: Value, b: Value) -> Value:
    """a where the condition holds, else b: one branch on numbers (both are computed), CasADi's
    ``if_else`` on symbols. With an array condition, elementwise."""
    if is_symbolic(condition, a, b):
        if not is_symbolic(condition):
            return a if bool(np.all(condition)) else b
        a, b = (_column(x) if isinstance(x, np.ndarray) else x for x in (a, b))
        return ca.if_else(condition, a, b)
    if np.ndim(condition) == 0:
        return a if condition else b
    return np.where(condition, a, b)


def logical_and(a: Value, b: Value) -> Value:
    return ca.logic_and(a, b) if is_symbolic(a, b) else bool(a) and bool(b)


def concatenate(parts: Sequence[Value]) -> Value:
    """The vectors (kᵢ,) one after the other, (Σ kᵢ,)."""
    if is_symbolic(*parts):
        return ca.vertcat(*(_column(p) for p in parts))
    return np.concatenate(parts)


def shift(line: Value, row: Value) -> tuple[Value, Value]:
    """A delay line's step: (its first row (m,), the line (k, m) without it and with ``row`` (m,) last)."""
    if is_symbolic(line, row):
        return line[0, :].T, ca.vertcat(line[1:, :], _column(row).T)
    return line[0], np.vstack((line[1:], row))


def zeros_like(a: Value) -> Value:
    """Zeros of a's shape."""
    return ca.SX.zeros(a.shape) if is_symbolic(a) else np.zeros(a.shape)


def pinv(A: Value) -> Value:
    """The Moore-Penrose pseudo-inverse A⁺ (m, k) of A (k, m): numpy's by SVD on numbers, CasADi's
    (Aᵀ(A Aᵀ)⁻¹ for a wide A of full rank) on symbols."""
    return ca.pinv(A) if is_symbolic(A) else np.linalg.pinv(A)


def inv(A: Value) -> Value:
    """A⁻¹ of a square A (k, k)."""
    return ca.inv(A) if is_symbolic(A) else np.linalg.inv(A)


def _column(a: Value) -> Value:
    """A vector as CasADi takes it: a (k,) array as a (k, 1) matrix; an expression as it is."""
    if isinstance(a, np.ndarray) and a.ndim == 1:
        return a.reshape(-1, 1)
    return a
