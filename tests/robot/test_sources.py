"""Where a robot model comes from: the package dirs that ``package://`` meshes resolve against,
found for a URDF anywhere on disk, and the meshes that do not resolve."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import ulps
from pinforce.robot.sources import (
    AddedFrame,
    RobotSource,
    find_package_dirs,
    mesh_filenames,
    missing_meshes,
    resolve_mesh,
)

MESHES = """<robot name="r">
  <link name="a"><visual><geometry><mesh filename="package://arm_description/meshes/a.stl"/></geometry></visual></link>
  <link name="b"><visual><geometry><mesh filename="package://arm_tools/meshes/b.stl"/></geometry></visual></link>
  <link name="c"><visual><geometry><mesh filename="../meshes/c.stl"/></geometry></visual></link>
  <link name="d"><visual><geometry><mesh filename="file://{absolute}"/></geometry></visual></link>
  <link name="e"><visual><geometry><mesh filename="package://arm_description/meshes/gone.stl"/></geometry></visual></link>
</robot>
"""


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    """ws/src/arm_description/urdf/r.urdf, its meshes, and a package ws/arm_tools beside src."""
    src = tmp_path / "ws" / "src"
    for relative in (
        "src/arm_description/meshes/a.stl",
        "arm_tools/meshes/b.stl",
        "src/arm_description/meshes/c.stl",
    ):
        path = tmp_path / "ws" / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("solid")
    absolute = tmp_path / "elsewhere" / "d.stl"
    absolute.parent.mkdir()
    absolute.write_text("solid")
    urdf = src / "arm_description" / "urdf" / "r.urdf"
    urdf.parent.mkdir()
    urdf.write_text(MESHES.format(absolute=absolute))
    return urdf


def test_a_urdf_by_path_finds_its_package_dirs() -> None:
    """The UR5's URDF given by path: package:// meshes resolve from the folders above it."""
    ur5 = pinforce.load_arm("ur5")
    urdf = Path(ur5.source.urdf)
    robot = pinforce.Robot.from_urdf(urdf, "tool0")
    assert robot.source is not None and robot.source.package_dirs == find_package_dirs(urdf)
    assert missing_meshes(urdf, robot.source.package_dirs) == []
    assert robot.n == 6
    np.testing.assert_allclose(
        robot.jacobian(np.ones(6)), ur5.jacobian(np.ones(6)), atol=ulps(ur5.jacobian(np.ones(6)), n=64)
    )
    summary = robot.source.describe()
    assert summary["robot_urdf"] == str(urdf) and summary["robot_missing_meshes"] == []


def test_package_dirs_are_found_above_the_urdf(workspace: Path) -> None:
    src, ws = workspace.parents[2], workspace.parents[3]
    # arm_description: an ancestor of that name, so its parent is the package dir;
    # arm_tools: the nearest ancestor that holds a folder of that name.
    assert find_package_dirs(workspace) == (str(src), str(ws))
    extra = ws / "vendor"
    assert find_package_dirs(workspace, [extra, src]) == (str(extra), str(src), str(ws))  # extra first, once


def test_meshes_resolve_by_package_relative_path_and_file_uri(workspace: Path) -> None:
    dirs = find_package_dirs(workspace)
    names = mesh_filenames(workspace)
    assert len(names) == 5
    resolved = [resolve_mesh(name, workspace, dirs) for name in names]
    assert all(path is not None and path.is_file() for path in resolved[:4])
    assert resolved[0] == workspace.parents[2] / "arm_description" / "meshes" / "a.stl"
    assert resolved[1] == workspace.parents[3] / "arm_tools" / "meshes" / "b.stl"
    assert resolved[4] is None
    assert missing_meshes(workspace, dirs) == ["package://arm_description/meshes/gone.stl"]
    assert resolve_mesh(names[1], workspace, []) is None  # no package dirs: a package:// mesh is not found


def test_an_unreadable_urdf_has_no_meshes(tmp_path: Path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot")
    assert mesh_filenames(bad) == [] and find_package_dirs(bad) == ()
    assert mesh_filenames(tmp_path / "absent.urdf") == []


def test_a_source_describes_what_a_viewer_needs(workspace: Path) -> None:
    source = RobotSource(
        str(workspace),
        find_package_dirs(workspace),
        "",
        (("finger", 0.01),),
        (AddedFrame("tip", "b", (0.0, 0.0, 0.2)),),
    )
    assert source.describe() == {
        "robot_urdf": str(workspace),
        "robot_example_robot_data": "",
        "robot_package_dirs": [str(workspace.parents[2]), str(workspace.parents[3])],
        "robot_locked_joints": {"finger": 0.01},
        "robot_added_frames": [{"name": "tip", "parent": "b", "offset_m": [0.0, 0.0, 0.2]}],
        "robot_missing_meshes": ["package://arm_description/meshes/gone.stl"],
        "robot_mjcf": "",
    }
