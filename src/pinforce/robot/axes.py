"""World axes named by letters, as a task names them ("xz", "xyz"), and the rows of a frame
Jacobian they pick."""

from __future__ import annotations

import numpy as np

from pinforce.errors import PinforceError

AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


def valid_axes(axes: str) -> bool:
    """Whether ``axes`` are distinct letters among x, y, z (at least one)."""
    return bool(axes) and all(a in AXIS_INDEX for a in axes) and len(set(axes)) == len(axes)


def check_axes(what: str, axes: str, example: str) -> None:
    """Raise :class:`PinforceError` unless ``axes`` are distinct letters among x, y, z."""
    if not valid_axes(axes):
        raise PinforceError(
            f"{what} '{axes}' are not valid; use distinct letters among x, y, z, e.g. {example}"
        )


def row_slice(axes: np.ndarray) -> slice | np.ndarray:
    """The rows ``axes`` of a (6, n) Jacobian as a slice if they are evenly spaced and increasing
    (a view, not a copy), else the indices themselves."""
    steps = set(np.diff(axes).tolist()) or {1}
    if len(steps) == 1 and (step := steps.pop()) > 0:
        return slice(int(axes[0]), int(axes[-1]) + 1, step)
    return axes
