"""urdf_for_mujoco: a URDF as MuJoCo reads it for the arm. Its meshes found by package:// and
relative paths; a mesh missing or that MuJoCo cannot read, a joint type it does not take, an
inertia it refuses: one line each, with nothing from MuJoCo on the terminal."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from pinforce.errors import URDFError
from pinforce.plants.mujoco_build import arm_model
from pinforce.plants.mujoco_urdf import urdf_for_mujoco
from pinforce.robot.model import Robot


def _tetrahedron() -> bytes:
    """A binary STL of a tetrahedron with 0.1 m edges along the axes."""
    corners = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], dtype="<f4")
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    records = np.zeros(len(faces), dtype=[("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
    records["corners"] = np.stack([corners[list(f)] for f in faces])
    return bytes(80) + np.uint32(len(faces)).tobytes() + records.tobytes()


def _arm_urdf(mesh: str = "", joint: str = "revolute", moments: float = 0.002) -> str:
    """A one-joint arm whose link collides through ``mesh`` (a URDF filename), if given."""
    collision = f'<collision><geometry><mesh filename="{mesh}"/></geometry></collision>' if mesh else ""
    return f"""<robot name="one">
  <link name="base"/>
  <joint name="j" type="{joint}"><parent link="base"/><child link="bar"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="bar">
    <inertial><origin xyz="0.1 0 0"/><mass value="1.0"/>
      <inertia ixx="{moments}" iyy="{moments}" izz="{moments}" ixy="0" ixz="0" iyz="0"/></inertial>
    {collision}
  </link>
  <joint name="tip_joint" type="fixed"><parent link="bar"/><child link="tip"/><origin xyz="0.2 0 0"/></joint>
  <link name="tip"/>
</robot>
"""


@pytest.fixture
def package(tmp_path: Path) -> Path:
    """A package folder ``one_description`` with an STL mesh and a URDF, under tmp_path/share."""
    root = tmp_path / "share" / "one_description"
    (root / "meshes").mkdir(parents=True)
    (root / "urdf").mkdir()
    (root / "meshes" / "bar.stl").write_bytes(_tetrahedron())
    return root


@pytest.mark.parametrize("mesh", ["package://one_description/meshes/bar.stl", "../meshes/bar.stl"])
def test_a_mesh_is_found_by_package_or_relative_path(package: Path, mesh: str) -> None:
    urdf = package / "urdf" / "one.urdf"
    urdf.write_text(_arm_urdf(mesh))
    robot = Robot.from_urdf(urdf, "tip", "xy", package_dirs=[str(package.parent)])
    arm = arm_model(robot)
    assert arm.model.nmesh == 1 and arm.model.ngeom == 1
    assert arm.model.geom_type[0] == mujoco.mjtGeom.mjGEOM_MESH


@pytest.mark.parametrize(
    ("mesh", "words"),
    [
        (
            "package://one_description/meshes/gone.stl",
            "mesh package://one_description/meshes/gone.stl of link 'bar'",
        ),
        ("../meshes/bar.dae", "MuJoCo cannot read mesh bar.dae of link 'bar'"),
        ("../meshes/broken.stl", "MuJoCo cannot build it"),
    ],
)
def test_a_mesh_mujoco_cannot_read_is_one_line(
    package: Path, capfd: pytest.CaptureFixture[str], mesh: str, words: str
) -> None:
    (package / "meshes" / "bar.dae").write_text("<COLLADA/>")
    (package / "meshes" / "broken.stl").write_text("solid nothing\nfacet\n")
    urdf = package / "urdf" / "one.urdf"
    urdf.write_text(_arm_urdf(mesh))
    robot = Robot.from_urdf(urdf, "tip", "xy", package_dirs=[str(package.parent)])
    capfd.readouterr()
    with pytest.raises(URDFError) as caught:
        arm_model(robot)
    message = str(caught.value)
    assert words in message and "\n" not in message and str(urdf) in message
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_a_joint_type_mujoco_does_not_take_is_one_line(package: Path) -> None:
    robot = Robot.from_urdf(_write(package, _arm_urdf()), "tip", "xy")
    assert robot.source is not None
    with pytest.raises(
        URDFError, match=r"^joint 'j' of .* is planar; the MuJoCo plant takes revolute, continuous"
    ):
        urdf_for_mujoco(robot.source, _arm_urdf(joint="planar"))


def test_a_link_mujoco_cannot_weigh_is_its_one_line(package: Path, capfd: pytest.CaptureFixture[str]) -> None:
    """Pinocchio takes a link of next to no inertia (1e-20 kg·m²); MuJoCo does not, and says so in
    one line."""
    robot = Robot.from_urdf(_write(package, _arm_urdf(moments=1e-20)), "tip", "xy")
    capfd.readouterr()
    with pytest.raises(URDFError, match=r"MuJoCo cannot build it: .*inertia.*Element name 'bar'") as caught:
        arm_model(robot)
    assert "\n" not in str(caught.value)
    assert capfd.readouterr().err == ""


def _write(package: Path, text: str) -> Path:
    path = package / "urdf" / "one.urdf"
    path.write_text(text)
    return path
