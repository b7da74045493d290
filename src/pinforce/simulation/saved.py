"""Reading a run folder back, trusting nothing in it: ``summary.json`` and ``trajectory.npz`` are checked
as they are read, so that a crafted or damaged folder costs one :class:`PinforceError` naming the file
and what is wrong, never a crash or an allocation of whatever a header claims.

- ``summary.json``: a JSON table; nesting too deep for the parser is refused (RecursionError), and the
  fields :meth:`Result.load` needs have their JSON types.
- ``trajectory.npz``: each array's ``.npy`` header is read first (``numpy.lib.format``), and the array is
  loaded only if it is numeric, at most :data:`MAX_ARRAY_BYTES`, and its header agrees with the size of
  its zip member. Then the shapes of the run's arrays are checked against each other
  (:func:`check_shapes`): t (N,) finite and strictly increasing; q, v, U (N, n); X, Xdot, Xd, Xd_dot, F
  (N, p); q and v finite (a run stops before it records a non-finite state).
"""

from __future__ import annotations

import json
import math
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from numpy.lib import format as npy

from pinforce.errors import PinforceError

MAX_ARRAY_BYTES = 1 << 30  # [B] the largest array read from a run folder (a 7-joint arm recording
# 10 min at dt = 1e-4 s holds 336 MB in q)
MAX_TOTAL_BYTES = 4 << 30  # [B] all of a run folder's arrays together
JOINT_ARRAYS, TASK_ARRAYS = ("q", "v", "U"), ("X", "Xdot", "Xd", "Xd_dot", "F")  # (N, n) and (N, p)
FINITE_ARRAYS = ("t", "q", "v")  # recorded states: always finite in a run's own folder


def read_summary(path: Path) -> dict[str, Any]:
    """The JSON table of ``path``, with the types :meth:`Result.load` reads; PinforceError otherwise."""
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PinforceError(f"{path} is not a run's summary: {exc}") from None
    except RecursionError:
        raise PinforceError(f"{path} is not a run's summary: its JSON is nested too deeply to read") from None
    if not isinstance(summary, dict):
        kind = type(summary).__name__
        raise PinforceError(f"{path} is not a run's summary: it holds a {kind}, not a table")
    missing = [k for k in ("dt_s", "integrator", "status", "message", "wall_time_s") if k not in summary]
    if missing:
        raise PinforceError(f"{path} is not a run's summary: it lacks {', '.join(missing)}")
    for key in ("dt_s", "wall_time_s"):
        value = summary[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise PinforceError(f"{path}: {key} must be a finite number [s], got {value!r}")
    for key in ("integrator", "status", "message"):
        if not isinstance(summary[key], str):
            raise PinforceError(f"{path}: {key} must be a string, got {summary[key]!r}")
    return summary


def read_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of the npz at ``path`` by name, each checked from its header before it is loaded."""
    arrays, total = {}, 0
    try:
        with zipfile.ZipFile(path) as archive:
            for info in archive.infolist():
                name = info.filename.removesuffix(".npy")
                with archive.open(info) as member:
                    shape, dtype = _header(path, name, member, info.file_size)
                    total += math.prod(shape) * dtype.itemsize
                    if total > MAX_TOTAL_BYTES:
                        raise PinforceError(
                            f"{path}: its arrays would take more than {MAX_TOTAL_BYTES / 2**30:g} GiB "
                            f"together (at '{name}'); a run folder's are read up to that"
                        )
                    member.seek(0)  # read_array reads the header again
                    array = npy.read_array(member, allow_pickle=False)
                if array.shape != shape or array.dtype != dtype:
                    raise PinforceError(f"{path}: the array '{name}' does not match its header")
                arrays[name] = np.asarray(array, dtype=float)  # the float64 of the run's arrays
    except PinforceError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, RuntimeError) as exc:
        raise PinforceError(f"{path} is not a run's arrays: {exc}") from None
    return arrays


def _header(path: Path, name: str, member: Any, size: int) -> tuple[tuple[int, ...], np.dtype]:
    """The shape and dtype of one ``.npy`` member, refused unless numeric and of a loadable size."""
    version = npy.read_magic(member)
    if version == (1, 0):
        shape, _, dtype = npy.read_array_header_1_0(member)
    elif version == (2, 0):
        shape, _, dtype = npy.read_array_header_2_0(member)
    else:
        raise PinforceError(f"{path}: the array '{name}' has .npy format {version}; 1.0 or 2.0 expected")
    if dtype.kind not in "iuf":
        raise PinforceError(f"{path}: the array '{name}' holds {dtype}, not numbers")
    nbytes = math.prod(shape) * dtype.itemsize
    if nbytes > MAX_ARRAY_BYTES:
        raise PinforceError(
            f"{path}: the array '{name}' of shape {shape} would take {nbytes / 2**30:.3g} GiB; "
            f"a run folder's arrays are read up to {MAX_ARRAY_BYTES / 2**30:g} GiB each"
        )
    if nbytes > size - member.tell():
        raise PinforceError(f"{path}: the array '{name}' claims shape {shape}, larger than its data")
    return shape, dtype


def check_shapes(path: Path, arrays: dict[str, np.ndarray], optional: dict[str, np.ndarray | None]) -> None:
    """The run's arrays agree: one time axis, joint arrays (N, n), task arrays (N, p), finite states.

    ``optional``: V (N,) and orientation_error (N, 3) where recorded, else None.
    """
    t = arrays["t"]
    if t.ndim != 1 or len(t) < 1:
        raise PinforceError(f"{path}: t must be a non-empty vector (N,) [s], got shape {t.shape}")
    wide = {k: arrays[k] for k in (*JOINT_ARRAYS, *TASK_ARRAYS)}
    for name, array in wide.items():
        if array.ndim != 2 or array.shape[1] < 1:
            raise PinforceError(f"{path}: {name} must be a table (N, columns), got shape {array.shape}")
    for group in (JOINT_ARRAYS, TASK_ARRAYS):
        widths = {name: wide[name].shape[1] for name in group}
        if len(set(widths.values())) > 1:
            raise PinforceError(f"{path}: {', '.join(group)} must have one width, got {widths}")
    expected = {"V": (len(t),), "orientation_error": (len(t), 3)}
    for name, extra in optional.items():
        if extra is not None and extra.shape != expected[name]:
            raise PinforceError(f"{path}: {name} must have shape {expected[name]}, got {extra.shape}")
    for name in FINITE_ARRAYS:
        bad = np.flatnonzero(~np.isfinite(arrays[name]).reshape(len(arrays[name]), -1).all(axis=1))
        if len(bad):
            raise PinforceError(f"{path}: {name} is not finite at sample {bad[0]} (of {len(t)})")
    if np.any(np.diff(t) <= 0.0):
        k = int(np.flatnonzero(np.diff(t) <= 0.0)[0])
        raise PinforceError(
            f"{path}: t must increase, but t[{k + 1}] = {t[k + 1]:g} s follows t[{k}] = {t[k]:g} s"
        )
