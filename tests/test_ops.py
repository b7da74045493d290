"""pinforce.ops: each operation gives on CasADi symbols, evaluated, what it gives on numbers, and on
numbers what numpy gives."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np
import pytest

from helpers import ulps
from pinforce import ops

RNG = np.random.default_rng(22)
a, b = RNG.standard_normal(3), RNG.standard_normal(3)
A, W = RNG.standard_normal((3, 3)) + 3.0 * np.eye(3), RNG.standard_normal((2, 3))
LINE = RNG.standard_normal((4, 3))

# name -> (the operation on its arguments, the arguments, numpy's answer)
CASES: dict[str, tuple[Callable[..., Any], tuple[Any, ...], Any]] = {
    "dot": (ops.dot, (a, b), a @ b),
    "mul": (ops.mul, (A, a), A @ a),
    "mul_t": (ops.mul_t, (W, a[:2]), W.T @ a[:2]),
    "norm": (ops.norm, (a,), np.linalg.norm(a)),
    "sqrt": (ops.sqrt, (abs(a),), np.sqrt(abs(a))),
    "sign": (ops.sign, (a,), np.sign(a)),
    "maximum": (ops.maximum, (a, b), np.maximum(a, b)),
    "clip": (ops.clip, (a, -0.5 * np.ones(3), 0.5 * np.ones(3)), np.clip(a, -0.5, 0.5)),
    "where": (lambda x, y: ops.where(ops.dot(x, y) > 0.0, x, y), (a, b), a if a @ b > 0.0 else b),
    "concatenate": (lambda x, y: ops.concatenate((x, y)), (a, b), np.concatenate((a, b))),
    "zeros_like": (ops.zeros_like, (a,), np.zeros(3)),
    "pinv": (ops.pinv, (W,), np.linalg.pinv(W)),
    "inv": (ops.inv, (A,), np.linalg.inv(A)),
}


def _on_symbols(op: Callable[..., Any], args: tuple[Any, ...]) -> np.ndarray:
    """op on symbols of the arguments' shapes, evaluated at the arguments."""
    symbols = [
        ca.SX.sym(f"x{i}", *np.shape(x)) if np.ndim(x) == 2 else ca.SX.sym(f"x{i}", len(x))
        for i, x in enumerate(args)
    ]
    out = op(*symbols)
    assert ops.is_symbolic(out)
    value = ca.Function("f", symbols, [out])(*args)
    return np.array(value).reshape(np.shape(op(*args)), order="F")


@pytest.mark.parametrize("name", sorted(CASES))
def test_an_operation_is_numpy_s_on_numbers_and_the_same_on_symbols(name: str) -> None:
    op, args, expected = CASES[name]
    got = op(*args)
    assert not ops.is_symbolic(got)
    np.testing.assert_allclose(got, expected, rtol=0.0, atol=ulps(np.abs(expected).max(), 1.0))
    np.testing.assert_allclose(_on_symbols(op, args), got, rtol=0.0, atol=ulps(np.abs(got).max(), 1.0, n=64))


def test_a_delay_line_gives_its_oldest_row_and_takes_the_new_one_last() -> None:
    oldest, line = ops.shift(LINE, a)
    assert np.array_equal(oldest, LINE[0]) and np.array_equal(line, np.vstack((LINE[1:], a)))
    s, r = ca.SX.sym("s", 4, 3), ca.SX.sym("r", 3)
    first, rest = ops.shift(s, r)
    values = ca.Function("f", [s, r], [first, rest])(LINE, a)
    assert np.array_equal(np.array(values[0]).ravel(), oldest) and np.array_equal(np.array(values[1]), line)


def test_a_branch_on_a_symbol_is_casadi_s_if_else_and_on_numbers_picks_one() -> None:
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [ops.where(x > 0.0, 2.0 * x, -x)])
    assert float(f(3.0)) == 6.0 and float(f(-3.0)) == 3.0
    assert ops.where(True, "a", "b") == "a" and ops.logical_and(1.0 > 0.0, 2.0 > 3.0) is False
    with pytest.raises(Exception, match=r"[Ss]ymbolic"):  # an `if` on a symbol cannot be traced
        bool(x > 0.0)
