"""Arms by name: the catalogue, frame Jacobians against finite differences for each
robot, meshes found through package dirs, and clear errors for unknown names."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinforce
from pinforce.robot.catalog import (
    ARMS,
    describe_arms,
    example_robot_data_file,
    known_arms,
    load_arm,
    load_visual_model,
)
from pinforce.robot.sources import missing_meshes


@pytest.fixture(scope="module")
def arms() -> dict[str, pinforce.Robot]:
    return {name: load_arm(name) for name in known_arms()}


def test_the_catalogue_has_the_issue_s_robots() -> None:
    assert {"ur5", "panda", "double_pendulum"} <= set(known_arms())


@pytest.mark.parametrize(
    "name, dof, frame, axes",
    [("ur5", 6, "tool0", "xyz"), ("panda", 7, "panda_hand_tcp", "xyz"), ("double_pendulum", 2, "tip", "yz")],
)
def test_arms_have_their_dof_and_end_effector(arms, name: str, dof: int, frame: str, axes: str) -> None:
    robot = arms[name]
    assert (robot.n, robot.end_effector, robot.task_axes) == (dof, frame, axes)
    assert robot.source is not None and robot.source.example_robot_data == name
    assert np.allclose(robot.model.gravity.linear, [0.0, 0.0, -9.81])


@pytest.mark.parametrize("name", sorted(ARMS))
def test_frame_jacobian_matches_finite_differences(arms, name: str) -> None:
    robot = arms[name]
    eps = 1e-7
    rng = np.random.default_rng(7)
    pin.seed(7)  # pin.randomConfiguration has a generator of its own
    for _ in range(5):
        q = pin.randomConfiguration(
            robot.model, -np.pi * np.ones(robot.model.nq), np.pi * np.ones(robot.model.nq)
        )
        J = robot.jacobian(q)
        J_fd = np.zeros_like(J)
        for i in range(robot.n):
            dq = np.zeros(robot.n)
            dq[i] = eps
            J_fd[:, i] = (
                robot.position(pin.integrate(robot.model, q, dq))
                - robot.position(pin.integrate(robot.model, q, -dq))
            ) / (2 * eps)
        np.testing.assert_allclose(J, J_fd, atol=1e-7)
        v = rng.normal(size=robot.n)
        np.testing.assert_allclose(robot.update(q, v).Xdot, J @ v, atol=1e-12)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_meshes_are_found_through_the_package_dirs(arms, name: str) -> None:
    robot = arms[name]
    assert robot.source is not None
    assert missing_meshes(Path(robot.source.urdf), robot.source.package_dirs) == []
    geometry = load_visual_model(robot)
    assert geometry.ngeoms > 5
    assert all(Path(g.meshPath).is_file() for g in geometry.geometryObjects)


def test_unknown_name_lists_the_known_ones() -> None:
    with pytest.raises(pinforce.UnknownRobot) as info:
        load_arm("ur6")
    message = str(info.value)
    assert "unknown robot 'ur6'" in message and "ur5" in message and "panda" in message
    assert "\n" not in message


def test_unknown_frame_of_a_named_arm_lists_its_frames() -> None:
    with pytest.raises(pinforce.FrameNotFound, match=r"'gripper' not found.*tool0"):
        load_arm("ur5", end_effector="gripper")


def test_listing_gives_dof_and_frame() -> None:
    rows = {r["name"]: r for r in describe_arms()}
    assert rows["panda"]["dof"] == 7 and rows["panda"]["end_effector"] == "panda_hand_tcp"
    assert rows["ur5"]["dof"] == 6 and rows["double_pendulum"]["dof"] == 2


def test_a_file_of_example_robot_data_is_found_in_its_robots_folder(arms) -> None:
    """The file of ``urdf = "example-robot-data:PATH"``, in the folder the catalogue's arms come from."""
    found = example_robot_data_file("kinova_description/robots/kinova.urdf")
    assert found is not None
    urdf, package_dirs = found
    ur5 = arms["ur5"].source
    assert (
        ur5 is not None and package_dirs == ur5.package_dirs
    )  # share/, where package://example-robot-data/ is
    assert urdf.is_file() and urdf.parents[2] == Path(ur5.urdf).parents[2]  # .../example-robot-data/robots
    assert missing_meshes(urdf, package_dirs) == []
    for missing in (
        "kinova_description/robots/nope.urdf",
        "kinova_description",
        "../robots/ur5.urdf",
        "/etc/hosts",
        "",
    ):
        assert example_robot_data_file(missing) is None


def test_planar3_by_name_is_the_paper_s_arm_from_the_shipped_urdf() -> None:
    """The paper's arm ships with pinforce: [robot] name = "planar3" is robots/planar3/planar3.urdf."""
    from helpers import PLANAR3

    robot = load_arm("planar3")
    assert (robot.n, robot.end_effector, robot.task_axes) == (3, "tip", "xz")
    assert robot.source is not None and Path(robot.source.urdf) == PLANAR3
    assert robot.source.example_robot_data == ""  # not an example-robot-data robot
    by_path = pinforce.Robot.from_urdf(PLANAR3, "tip", "xz")
    q = np.array([0.5, -1.0, -0.5])
    assert np.array_equal(robot.mass_matrix(q), by_path.mass_matrix(q))
    assert "planar3" in {row["name"] for row in describe_arms()}
