"""World axes by letters: which names are valid, and the Jacobian rows they pick."""

from __future__ import annotations

import numpy as np
import pytest

from pinforce.errors import PinforceError
from pinforce.robot.axes import AXIS_INDEX, check_axes, row_slice, valid_axes


@pytest.mark.parametrize("axes", ["x", "xz", "zx", "xyz", "zyx"])
def test_distinct_letters_among_x_y_z_are_valid(axes: str) -> None:
    assert valid_axes(axes)
    check_axes("task axes", axes, "'xz'")


@pytest.mark.parametrize("axes", ["", "xw", "xx", "xyzx", "X"])
def test_anything_else_is_refused_with_an_example(axes: str) -> None:
    assert not valid_axes(axes)
    with pytest.raises(PinforceError, match=r"rotation axes '.*' are not valid; .* e\.g\. 'xyz'"):
        check_axes("rotation axes", axes, "'xyz'")


@pytest.mark.parametrize(
    ("axes", "rows"),
    [("xyz", slice(0, 3, 1)), ("xz", slice(0, 3, 2)), ("y", slice(1, 2, 1)), ("yz", slice(1, 3, 1))],
)
def test_evenly_spaced_increasing_rows_are_a_slice(axes: str, rows: slice) -> None:
    assert row_slice(np.array([AXIS_INDEX[a] for a in axes])) == rows


def test_other_rows_are_their_indices_and_pick_the_same_rows() -> None:
    J = np.arange(36.0).reshape(6, 6)
    for axes in ("zx", "zyx"):
        indices = np.array([AXIS_INDEX[a] for a in axes])
        rows = row_slice(indices)
        assert isinstance(rows, np.ndarray)
        np.testing.assert_array_equal(J[rows], J[indices])
