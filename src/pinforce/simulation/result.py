"""The recorded result of a run, its summary figures and its files."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.errors import PinforceError
from pinforce.files import atomic, write_text

COMPLETED, DIVERGED, INTERRUPTED = "completed", "diverged", "interrupted"
STOPPED = "stopped"  # by a robot's safety supervisor (pinforce.plants.franka), the arm left holding
SUMMARY, ARRAYS_FILE = "summary.json", "trajectory.npz"  # a run's files

# The arrays every run records; the controller's named terms and V (17) come beside them.
ARRAYS = ("t", "q", "v", "X", "Xdot", "Xd", "Xd_dot", "U", "F")

OPTIONAL = ("V", "orientation_error")  # arrays some runs record

# Metadata keys read back by Result.load: the labels, the controller's terms, and what the scene needs.
METADATA = (
    *("scenario", "robot", "environment", "controller", "controller_title", "terms", "surface"),
    *("urdf", "end_effector", "task_axes", "robot_package_dirs", "robot_locked_joints", "robot_added_frames"),
    "robot_mjcf",
)


@dataclass
class Result:
    """Samples of a run, time along the first axis; sample k is the state at t[k]
    and what the controller and environment computed from it.

    Shapes: t (N,) [s]; q, v (N, n) [rad], [rad/s]; X, Xdot, Xd, Xd_dot (N, p) [m], [m/s];
    U (N, n) [N·m]; F (N, p) [N]. ``terms``: the controller's named terms by name,
    (N, n), (N, p) or (N,) in the units its ``terms`` metadata gives; V (N,) [J] is
    the Lyapunov function (17) for the laws that have it, else None. ``orientation_error``
    (N, 3) [rad] is log(R_d Rᵀ) of a pose task (world-aligned), else None. The run's timing [s]:
    ``wall_time_s`` of its stepping loop only, and ``compile_time_s`` of building its compiled loop
    when a run built one (the compiled backend's first use; None otherwise).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    X: np.ndarray
    Xdot: np.ndarray
    Xd: np.ndarray
    Xd_dot: np.ndarray
    U: np.ndarray
    F: np.ndarray
    dt: float
    integrator: str
    terms: dict[str, np.ndarray] = field(default_factory=dict)
    V: np.ndarray | None = None
    orientation_error: np.ndarray | None = None
    status: str = COMPLETED
    message: str = ""
    wall_time_s: float = 0.0
    compile_time_s: float | None = None  # [s] building its compiled loop (first use), not in wall_time_s
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def steps(self) -> int:
        """Integration steps taken (samples − 1)."""
        return max(len(self.t) - 1, 0)

    @property
    def error(self) -> np.ndarray:
        """Euclidean tracking error |Xd − X| per sample, shape (N,) [m]."""
        return np.linalg.norm(self.Xd - self.X, axis=1)

    @property
    def force_magnitude(self) -> np.ndarray:
        """|F| per sample, shape (N,) [N]."""
        return np.linalg.norm(self.F, axis=1)

    @property
    def orientation_angle(self) -> np.ndarray | None:
        """The angle of R_d Rᵀ per sample (N,) [rad] of a pose task, else None."""
        e_R = self.orientation_error
        return None if e_R is None else np.linalg.norm(e_R, axis=1)

    def arrays(self) -> dict[str, np.ndarray]:
        """Every recorded array by name: :data:`ARRAYS`, the terms, V and the orientation error if
        recorded."""
        out = {name: getattr(self, name) for name in ARRAYS}
        out.update(self.terms)
        for name in OPTIONAL:
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        return out

    def summary(self) -> dict[str, Any]:
        """The figures of the summary.json contract (plus status and metadata)."""
        err, force = self.error, self.force_magnitude
        duration = float(self.t[-1] - self.t[0]) if len(self.t) else 0.0
        out: dict[str, Any] = dict(self.metadata)
        out.update(
            status=self.status,
            message=self.message,
            integrator=self.integrator,
            duration_s=duration,
            steps=self.steps,
            dt_s=self.dt,
            rms_error_m=_rms(err),
            max_error_m=_max(err),
            final_error_m=float(err[-1]) if len(err) else float("nan"),
            max_abs_torque_nm=_max(np.abs(self.U)),
            max_abs_torque_per_joint_nm=np.abs(self.U).max(axis=0).tolist() if len(self.U) else [],
            max_force_n=_max(force),
            rms_force_n=_rms(force),
            final_force_n=float(force[-1]) if len(force) else float("nan"),
            **self._orientation_summary(),
            wall_time_s=self.wall_time_s,
            real_time_factor=duration / self.wall_time_s if self.wall_time_s > 0 else float("inf"),
        )
        if self.compile_time_s is not None:
            out["compile_time_s"] = self.compile_time_s
        return out

    def _orientation_summary(self) -> dict[str, float]:
        angle = self.orientation_angle
        if angle is None or not len(angle):
            return {}
        return {
            "rms_orientation_error_rad": _rms(angle),
            "max_orientation_error_rad": _max(angle),
            "final_orientation_error_rad": float(angle[-1]),
        }

    def save(self, out_dir: Path) -> None:
        """Write ``trajectory.npz`` and ``summary.json`` into out_dir (created if needed)."""
        out_dir.mkdir(parents=True, exist_ok=True)
        arrays: dict[str, Any] = self.arrays()
        with atomic(out_dir / ARRAYS_FILE) as tmp:
            np.savez_compressed(tmp, **arrays)
        write_text(out_dir / SUMMARY, json.dumps(jsonable(self.summary()), indent=2) + "\n")

    @classmethod
    def load(cls, out_dir: Path) -> Result:
        """Read back what :meth:`save` wrote; a :class:`PinforceError` naming the file and what is
        wrong with it if the folder does not hold one run's files."""
        from pinforce.simulation.saved import check_shapes, read_arrays, read_summary

        summary_path, npz_path = out_dir / SUMMARY, out_dir / ARRAYS_FILE
        summary = read_summary(summary_path)
        found = read_arrays(npz_path)
        missing = [name for name in ARRAYS if name not in found]
        if missing:
            raise PinforceError(f"{npz_path} lacks the array{'s' * (len(missing) > 1)} {', '.join(missing)}")
        arrays = {name: found[name] for name in ARRAYS}
        terms = {name: a for name, a in found.items() if name not in (*ARRAYS, *OPTIONAL)}
        V, orientation_error = (found.get(name) for name in OPTIONAL)
        lengths = {name: len(a) for name, a in found.items() if a.ndim >= 1}
        if len(set(lengths.values())) > 1 or any(a.ndim < 1 for a in arrays.values()):
            raise PinforceError(f"{npz_path} has arrays of different lengths: {lengths}")
        check_shapes(npz_path, arrays, {"V": V, "orientation_error": orientation_error})
        return cls(
            **arrays,
            dt=summary["dt_s"],
            integrator=summary["integrator"],
            terms=terms,
            V=V,
            orientation_error=orientation_error,
            status=summary["status"],
            message=summary["message"],
            wall_time_s=summary["wall_time_s"],
            compile_time_s=summary.get("compile_time_s"),
            metadata={k: summary[k] for k in METADATA if k in summary},
        )


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2))) if len(x) else float("nan")


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if x.size else float("nan")


def jsonable(value: Any) -> Any:
    """``value`` with numpy arrays and numbers made JSON types; non-finite floats become null."""
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value
