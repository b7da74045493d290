"""Gain matrices from TOML values, and their checks."""

from __future__ import annotations

import numpy as np
import pytest

from pinforce.errors import InvalidGain
from pinforce.matrices import as_matrix, check_gain, fmt, min_eigenvalue


def test_a_scalar_a_diagonal_and_a_matrix() -> None:
    np.testing.assert_array_equal(as_matrix("Kp", 3.0, 2), 3.0 * np.eye(2))
    np.testing.assert_array_equal(as_matrix("Kp", [1.0, 2.0], 2), np.diag([1.0, 2.0]))
    A = [[2.0, 1.0], [1.0, 2.0]]
    np.testing.assert_array_equal(as_matrix("Kp", A, 2), A)


def test_a_wrong_shape_names_the_gain_and_the_shapes_it_takes() -> None:
    with pytest.raises(InvalidGain, match=r"gain Kv has shape \(3,\); expected 2 diagonal entries"):
        as_matrix("Kv", [1.0, 2.0, 3.0], 2)


@pytest.mark.parametrize(
    ("A", "definite", "fragment"),
    [
        (np.array([[1.0, 2.0], [0.0, 1.0]]), False, "must be symmetric"),
        (np.diag([1.0, -1.0]), False, "must be positive semidefinite"),
        (np.diag([1.0, 0.0]), True, "must be positive definite"),
        (np.diag([1.0, np.nan]), False, "non-finite"),
        (np.eye(3), False, "expected (2, 2)"),
    ],
)
def test_bad_gains_are_refused(A: np.ndarray, definite: bool, fragment: str) -> None:
    with pytest.raises(InvalidGain) as info:
        check_gain("Kp", A, 2, definite)
    assert fragment in str(info.value)


def test_the_smallest_eigenvalue_is_that_of_the_symmetric_part() -> None:
    assert min_eigenvalue(np.array([[2.0, 2.0], [0.0, 2.0]])) == pytest.approx(1.0)
    assert fmt(np.array([1.0, 2.5])) == "[1, 2.5]"
