"""Finished runs side by side: their error, force and torque overlaid, and their figures in one table.

``pinforce compare RUN_DIR RUN_DIR ... [--out DIR]`` reads each run folder (its
``summary.json`` and ``trajectory.npz``), writes ``compare.png`` and ``compare.csv``
into DIR and prints the table. The figures are those of :meth:`Result.summary`,
recomputed from the recorded arrays. Beside them, the gap of each run to the first
(:mod:`pinforce.viewing.gap`: path, force and torques on a common time base, for a
simulation against a robot run), in ``compare_gap.csv``, ``compare_path.png`` and
``compare_torques.png``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.errors import PinforceError
from pinforce.files import atomic
from pinforce.simulation.result import ARRAYS_FILE, SUMMARY, Result

COLUMNS = (  # summary key, heading, scale, unit
    ("rms_error_m", "rms error", 1e3, "mm"),
    ("max_error_m", "max error", 1e3, "mm"),
    ("final_error_m", "final error", 1e3, "mm"),
    ("max_abs_torque_nm", "max |U|", 1.0, "N·m"),
    ("rms_force_n", "rms |F|", 1.0, "N"),
    ("final_force_n", "final |F|", 1.0, "N"),
)
ORIENTATION_COLUMNS = (  # beside them when a run is a pose task; "-" for the position tasks
    ("rms_orientation_error_rad", "rms orientation", 1.0, "rad"),
    ("max_orientation_error_rad", "max orientation", 1.0, "rad"),
)


def load_run(run_dir: Path) -> Result:
    """The run recorded in a folder, or a :class:`PinforceError` if it is not a run folder."""
    if not (run_dir / SUMMARY).is_file() or not (run_dir / ARRAYS_FILE).is_file():
        raise PinforceError(f"{run_dir} is not a run folder: it needs {SUMMARY} and {ARRAYS_FILE}")
    return Result.load(run_dir)


def labels_of(run_dirs: list[Path]) -> list[str]:
    """Short distinct names: the folder names, with their parents where two are alike."""
    names = [d.resolve().name for d in run_dirs]
    if len(set(names)) == len(names):
        return names
    return [f"{d.resolve().parent.name}/{d.resolve().name}" for d in run_dirs]


def comparison_rows(labels: list[str], results: list[Result]) -> list[dict[str, Any]]:
    """One row per run: its label, what it ran, its status and the :data:`COLUMNS` figures (SI)."""
    rows = []
    columns = columns_of(results)
    for label, result in zip(labels, results, strict=True):
        s = result.summary()
        row = {"run": label, **{k: s.get(k, "") for k in ("scenario", "controller", "environment", "status")}}
        row.update({key: s.get(key, math.nan) for key, *_ in columns})
        rows.append(row)
    return rows


def columns_of(results: list[Result]) -> tuple[tuple[str, str, float, str], ...]:
    """:data:`COLUMNS`, and :data:`ORIENTATION_COLUMNS` if one of the runs holds the tool's orientation."""
    pose = any(result.orientation_error is not None for result in results)
    return COLUMNS + ORIENTATION_COLUMNS if pose else COLUMNS


def format_table(rows: list[dict[str, Any]]) -> str:
    """The rows as an aligned text table, in the units of :data:`COLUMNS`."""
    columns = COLUMNS + tuple(c for c in ORIENTATION_COLUMNS if rows and c[0] in rows[0])
    head = ["run", "controller", "status"] + [f"{name} [{unit}]" for _, name, _, unit in columns]
    body = [
        [str(r["run"]), str(r["controller"]), str(r["status"])]
        + [_cell(r[key], scale, 4 if unit == "rad" else 2) for key, _, scale, unit in columns]
        for r in rows
    ]
    lines = [head, *body]
    widths = [max(len(line[i]) for line in lines) for i in range(len(head))]
    text = ("  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)).rstrip() for line in lines)
    return "\n".join(text)


def _cell(value: float, scale: float, digits: int) -> str:
    return "-" if math.isnan(value) else f"{scale * value:.{digits}f}"


def plot_comparison(labels: list[str], results: list[Result], path: Path) -> None:
    """Tracking error, contact force and the largest joint torque against time, one line per run."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 6.4))
    axs = fig.subplots(3, 1, sharex=True)
    for label, r in zip(labels, results, strict=True):
        axs[0].plot(r.t, 1e3 * r.error, label=label)
        axs[1].plot(r.t, r.force_magnitude, label=label)
        axs[2].plot(r.t, np.abs(r.U).max(axis=1) if len(r.U) else r.t * 0.0, label=label)
    axs[0].set_ylabel("|Xd − X| [mm]")
    axs[0].set_title("Runs compared")
    axs[1].set_ylabel("|F| [N]")
    axs[2].set_ylabel("max |Uᵢ| [N·m]")
    axs[2].set_xlabel("t [s]")
    axs[0].legend(fontsize=8)
    for ax in axs:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    with atomic(path) as tmp:
        fig.savefig(tmp, dpi=120)


def compare(run_dirs: list[Path], out_dir: Path) -> list[dict[str, Any]]:
    """Write the comparison of the runs into out_dir (:func:`compare_with_gaps`); returns the table's rows."""
    return compare_with_gaps(run_dirs, out_dir)[0]


def compare_with_gaps(
    run_dirs: list[Path], out_dir: Path
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Write ``compare.png``, ``compare.csv`` and the gap to the first run (``compare_gap.csv``,
    ``compare_path.png``, ``compare_torques.png``) into out_dir; returns the rows of both tables."""
    from pinforce.viewing import gap

    if len(run_dirs) < 2:
        raise PinforceError(f"give at least two run folders to compare, got {len(run_dirs)}")
    results = [load_run(d) for d in run_dirs]
    labels = labels_of(run_dirs)
    rows = comparison_rows(labels, results)
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_csv(out_dir / "compare.csv", rows)
    plot_comparison(labels, results, out_dir / "compare.png")
    gaps = gap.gap_rows(labels, results)
    _write_csv(out_dir / "compare_gap.csv", gaps)
    gap.plot_paths(labels, results, out_dir / "compare_path.png")
    gap.plot_torques(labels, results, out_dir / "compare_torques.png")
    return rows, gaps


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    with atomic(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
