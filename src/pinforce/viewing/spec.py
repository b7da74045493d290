"""What the viewer's scene reads from a run's metadata beyond its arrays: the robot's URDF, how the run
built its model from it, the end-effector frame, the task axes and the environment's surface
(see :func:`pinforce.scenario.run.describe`). Imports no meshcat."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.errors import ViewerError
from pinforce.robot.axes import valid_axes
from pinforce.robot.sources import AddedFrame, RobotSource
from pinforce.world.environments.base import Surface


@dataclass(frozen=True)
class SceneSpec:
    """What the scene needs beyond the recorded arrays, read from a run's metadata."""

    urdf: Path
    end_effector: str
    task_axes: str  # task coordinate i is world axis task_axes[i]
    surface: Surface | None = None  # the environment's, in task coordinates
    # How the run built its model from the URDF (scenario.run.describe, RobotSource.describe):
    package_dirs: tuple[str, ...] = ()
    locked_joints: tuple[tuple[str, float], ...] = ()
    added_frames: tuple[AddedFrame, ...] = ()
    mjcf: bool = False  # the file ``urdf`` is a MuJoCo scene (MJCF), the model's file all the same

    def source(self) -> RobotSource:
        """The robot's source, with the URDF's own folder as a last package dir."""
        if self.mjcf:
            return RobotSource("", (), "", self.locked_joints, self.added_frames, mjcf=str(self.urdf))
        dirs = (*self.package_dirs, str(self.urdf.parent))
        return RobotSource(str(self.urdf), dirs, "", self.locked_joints, self.added_frames)

    @classmethod
    def from_metadata(cls, metadata: dict[str, Any]) -> SceneSpec:
        """The spec of a run's metadata (its summary.json); a :class:`ViewerError` naming the key and what
        is wrong with it for metadata that an older pinforce, or no pinforce, wrote."""
        missing = [k for k in ("urdf", "end_effector", "task_axes") if k not in metadata]
        if missing:
            raise ViewerError(
                f"the run's summary.json lacks {', '.join(missing)} (an older pinforce wrote it); rerun it"
            )
        for key in ("urdf", "end_effector", "task_axes"):
            if not isinstance(metadata[key], str):
                raise ViewerError(f"the run's summary.json: {key} must be a string, got {metadata[key]!r}")
        axes = metadata["task_axes"]
        if not valid_axes(axes):
            raise ViewerError(
                f"the run's summary.json: task_axes '{axes}' are not distinct letters among x, y, z"
            )
        urdf = Path(metadata["urdf"])
        if not urdf.is_file():
            raise ViewerError(f"the run's URDF is no longer at {urdf}; run the scenario again")
        surface = metadata.get("surface")
        try:
            dirs = tuple(_strings(metadata.get("robot_package_dirs") or ()))
            locked = tuple(
                (str(name), _number(value))
                for name, value in dict(metadata.get("robot_locked_joints") or {}).items()
            )
            added = tuple(
                AddedFrame(str(f["name"]), str(f["parent"]), _offset(f["offset_m"]))
                for f in metadata.get("robot_added_frames") or ()
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ViewerError(f"the run's summary.json describes its robot's model wrongly: {exc}") from None
        return cls(
            urdf,
            metadata["end_effector"],
            axes,
            surface_of(surface, len(axes)) if surface else None,
            dirs,
            locked,
            added,
            bool(metadata.get("robot_mjcf")),
        )


def _strings(values: Any) -> list[str]:
    if not isinstance(values, (list, tuple)) or not all(isinstance(v, str) for v in values):
        raise TypeError(f"a list of strings expected, got {values!r}")
    return list(values)


def _offset(values: Any) -> tuple[float, float, float]:
    x, y, z = (_number(v) for v in values)
    return x, y, z


def _number(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"a finite number expected, got {value!r}")
    return float(value)


def surface_of(data: Any, p: int) -> Surface:
    """The surface a run's summary.json holds, ``{"vertices": (m, p), "faces": (f, p)}`` in task
    coordinates: segments for p = 2, triangles for p = 3, every index a vertex; ViewerError otherwise."""
    kind = "segments" if p == 2 else "triangles"
    if not isinstance(data, dict) or set(data) != {"vertices", "faces"}:
        keys = ", ".join(map(str, data)) if isinstance(data, dict) else type(data).__name__
        raise ViewerError(
            f"the run's summary.json holds a surface of an unknown kind ({keys}); "
            "the viewer draws {vertices, faces} only"
        )
    try:
        vertices = np.asarray(data["vertices"], dtype=float)
        faces = np.asarray(data["faces"])
    except (TypeError, ValueError) as exc:
        raise ViewerError(f"the run's summary.json holds a surface that is not numbers: {exc}") from None
    if p not in (2, 3) or vertices.ndim != 2 or vertices.shape[1] != p or not np.isfinite(vertices).all():
        raise ViewerError(
            f"the run's surface must have finite vertices (m, {p}) for its {p} task axes, "
            f"got shape {vertices.shape}"
        )
    if faces.ndim != 2 or faces.shape[1] != p or faces.dtype.kind not in "iu" or len(faces) == 0:
        raise ViewerError(f"the run's surface must have {kind}, faces (f, {p}) of indices, got {faces.shape}")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise ViewerError(f"the run's surface has a face index outside its {len(vertices)} vertices")
    return Surface(vertices, faces.astype(int))
