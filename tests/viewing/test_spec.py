"""What the scene reads from a run's metadata (SceneSpec): the robot as the run built it, or a one-line
reason it cannot."""

from __future__ import annotations

from pathlib import Path

import pytest

import pinforce
from helpers import PAPER, PLANAR3, ROOT
from pinforce.robot.build import visual_geometry
from pinforce.scenario.run import describe
from pinforce.viewing.spec import SceneSpec


@pytest.fixture(scope="module")
def metadata() -> dict[str, object]:
    """What the paper's run keeps for the viewer (as its summary.json does)."""
    setup = pinforce.build(pinforce.load_scenario(PAPER))
    return describe(setup, setup.loop.trajectory.sample(0.0).Xd[None])


def test_the_spec_is_read_from_the_metadata(metadata: dict[str, object]) -> None:
    spec = SceneSpec.from_metadata(metadata)
    assert (spec.urdf, spec.end_effector, spec.task_axes) == (PLANAR3, "tip", "xz")
    assert spec.surface is not None and spec.surface.vertices.shape[1] == 2
    assert spec.source().urdf == str(PLANAR3) and spec.source().package_dirs[-1] == str(PLANAR3.parent)


def test_the_spec_keeps_how_the_run_built_its_model(metadata: dict[str, object]) -> None:
    """Locked joints and added frames, as RobotSource.describe writes them."""
    extra = {
        "robot_locked_joints": {"joint3": 0.25},
        "robot_added_frames": [{"name": "pen", "parent": "tip", "offset_m": [0.0, 0.0, 0.05]}],
        "surface": None,
    }
    spec = SceneSpec.from_metadata({**metadata, **extra})
    assert spec.locked_joints == (("joint3", 0.25),) and spec.surface is None
    (frame,) = spec.added_frames
    assert (frame.name, frame.parent, frame.offset) == ("pen", "tip", (0.0, 0.0, 0.05))


def test_scene_metadata_must_name_the_robot() -> None:
    with pytest.raises(pinforce.ViewerError, match="urdf, end_effector, task_axes"):
        SceneSpec.from_metadata({"scenario": "paper"})


def test_a_urdf_that_moved_is_refused(metadata: dict[str, object], tmp_path: Path) -> None:
    with pytest.raises(pinforce.ViewerError, match="no longer at"):
        SceneSpec.from_metadata({**metadata, "urdf": str(tmp_path / "gone.urdf")})


def test_a_run_of_an_mjcf_robot_is_drawn_from_its_scene() -> None:
    """An MJCF run's metadata names the scene as its model's file; the spec rebuilds that source,
    whose meshes are the scene's geoms (the table beside the arm)."""
    scene = ROOT / "examples" / "mjcf" / "planar3_scene.xml"
    setup = pinforce.build(pinforce.load_scenario(ROOT / "examples" / "mjcf" / "planar3_mjcf.toml"))
    metadata = describe(setup, setup.loop.trajectory.sample(0.0).Xd[None])
    spec = SceneSpec.from_metadata(metadata)
    assert spec.mjcf and spec.urdf == scene.resolve()
    source = spec.source()
    assert source.mjcf == str(scene.resolve()) and source.urdf == ""
    assert "table" in {g.name for g in visual_geometry(source).geometryObjects}
