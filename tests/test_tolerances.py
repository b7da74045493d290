"""No test compares at a bare absolute tolerance below 1e-13.

A bare ``atol=1e-15`` or ``abs(x) < 1e-15`` holds on one CPU's libm and not on another's: the suite
failed on AMD EPYC with 1.11e-15 where Intel gave less. A tolerance at machine precision is scaled to
its operands (``helpers.ulps(magnitude)``: a few eps of their size). A bare one stays only where the
result is exact in floating point (a copy, a product by zero, an equality the code builds); its line
then says why, in a comment ``# tol: <reason>``.
"""

from __future__ import annotations

import ast

from helpers import ROOT

FLOOR = 1e-13
TOLERANCE_KEYWORDS = {"atol", "abs", "abs_tol", "tol", "tolerance"}
POSITIONAL_ATOL = {"assert_allclose": 3, "allclose": 3, "isclose": 3}  # (a, b, rtol, atol)
MARK = "# tol:"


def _small(node: ast.AST) -> bool:
    """A bare number (or its negation) in (0, FLOOR)."""
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        node = node.operand
    return (
        isinstance(node, ast.Constant)
        and isinstance(node.value, float | int)
        and not isinstance(node.value, bool)
        and 0 < abs(node.value) < FLOOR
    )


def _callee(call: ast.Call) -> str:
    f = call.func
    return f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""


def bare_tolerances(source: str) -> list[int]:
    """The lines of ``source`` that compare at a bare absolute tolerance below FLOOR, unmarked."""
    tree = ast.parse(source)
    lines = source.splitlines()
    found: set[int] = set()
    for stmt in ast.walk(tree):
        if not isinstance(stmt, ast.stmt) or isinstance(stmt, ast.FunctionDef | ast.ClassDef | ast.If):
            continue
        span = range(stmt.lineno, (stmt.end_lineno or stmt.lineno) + 1)
        if any(MARK in lines[i - 1] for i in span):
            continue
        for node in ast.walk(stmt):
            hits: list[ast.AST] = []
            if isinstance(node, ast.Call):
                hits += [k.value for k in node.keywords if k.arg in TOLERANCE_KEYWORDS]
                index = POSITIONAL_ATOL.get(_callee(node))
                if index is not None and len(node.args) > index:
                    hits.append(node.args[index])
            elif isinstance(node, ast.Compare) and any(
                isinstance(op, ast.Lt | ast.LtE | ast.Gt | ast.GtE) for op in node.ops
            ):
                hits += [node.left, *node.comparators]
            found |= {h.lineno for h in hits if _small(h)}
    return sorted(found)


def test_no_bare_absolute_tolerance_below_1e_13() -> None:
    offenders = [
        f"{path.relative_to(ROOT)}:{line}"
        for path in sorted((ROOT / "tests").rglob("*.py"))
        for line in bare_tolerances(path.read_text(encoding="utf-8"))
    ]
    assert not offenders, (
        "bare absolute tolerances below 1e-13 (scale them with helpers.ulps, or mark an exact case "
        f"'{MARK} <why>'):\n" + "\n".join(offenders)
    )


def test_the_check_finds_each_form_and_honours_the_mark() -> None:
    source = """
import numpy as np, pytest
def test_x(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-16)
    assert abs(a - b) < 1e-15
    assert 1e-14 >= abs(a)
    assert a == pytest.approx(b, abs=2e-15)
    assert np.allclose(a, b, 0, 1e-15)
    assert abs(a) < 1e-15 * abs(b)
    np.testing.assert_allclose(a, b, atol=1e-12)
    assert abs(a - b) < 1e-15  # tol: a copy, exact
    assert np.isclose(
        a, b, atol=1e-15  # tol: exact by construction
    )
"""
    assert bare_tolerances(source) == [4, 5, 6, 7, 8]
