"""What the viewer's scene reads from a run's metadata beyond its arrays: the robot's URDF, how the run
built its model from it, the end-effector frame, the task axes and the environment's surface
(see :func:`pinforce.scenario.run.describe`). Imports no meshcat."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pinforce.errors import ViewerError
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

    def source(self) -> RobotSource:
        """The robot's source, with the URDF's own folder as a last package dir."""
        dirs = (*self.package_dirs, str(self.urdf.parent))
        return RobotSource(str(self.urdf), dirs, "", self.locked_joints, self.added_frames)

    @classmethod
    def from_metadata(cls, metadata: dict[str, Any]) -> SceneSpec:
        missing = [k for k in ("urdf", "end_effector", "task_axes") if k not in metadata]
        if missing:
            raise ViewerError(
                f"the run's summary.json lacks {', '.join(missing)} (an older pinforce wrote it); rerun it"
            )
        urdf = Path(metadata["urdf"])
        if not urdf.is_file():
            raise ViewerError(f"the run's URDF is no longer at {urdf}; run the scenario again")
        surface = metadata.get("surface")
        return cls(
            urdf,
            metadata["end_effector"],
            metadata["task_axes"],
            Surface.from_json(surface) if surface else None,
            tuple(metadata.get("robot_package_dirs") or ()),
            tuple(
                (name, float(value)) for name, value in (metadata.get("robot_locked_joints") or {}).items()
            ),
            tuple(
                AddedFrame(f["name"], f["parent"], tuple(f["offset_m"]))
                for f in metadata.get("robot_added_frames") or ()
            ),
        )
