"""Scenario keys for arms: robot by name or URDF, 3-D trajectories, the plane wall, the null-space term."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PLANAR3, ROOT

import pinforce

UR5 = ROOT / "examples" / "scenarios" / "ur5_table.toml"


def test_ur5_scenario_builds_what_it_says() -> None:
    setup = pinforce.build(pinforce.load_scenario(UR5))
    assert setup.robot.name == "ur5" and setup.robot.p == 3
    assert isinstance(setup.loop.controller, pinforce.NullSpacePosture)
    np.testing.assert_array_equal(setup.loop.controller.posture, setup.q0)
    wall, circle = setup.environment, setup.loop.trajectory
    assert isinstance(wall, pinforce.PlaneWall) and wall.normal_stiffness == 1500.0
    assert isinstance(circle, pinforce.Circle3D) and circle.radius == 0.15
    # The reference lies depth = 6 mm inside the table; the circle itself is on it.
    np.testing.assert_allclose(circle.center, [0.45, 0.11, 0.15 - 0.006])
    np.testing.assert_allclose(setup.robot.position(setup.q0), circle.sample(0.0).Xd, atol=1e-9)
    assert setup.condition.holds and setup.condition.margin == 800.0


@pytest.mark.parametrize(
    "changes, pattern",
    [
        ({"robot": {"name": "ur5"}}, "has both 'urdf' and 'name'"),
        ({"robot": {"urdf": ""}}, "needs exactly one of 'urdf'"),
        ({"robot": {"ik_max_iterations": 2.5}}, "robot.ik_max_iterations must be a whole number"),
        ({"robot": {"package_dirs": [1]}}, "robot.package_dirs must be a list of strings"),
        (
            {"trajectory": {"type": "spiral"}},
            "unknown trajectory type 'spiral'; known: circle, circle3d, segment",
        ),
        ({"environment": {"type": "plane"}}, "missing key 'environment.plane.point'"),
        ({"environment": {"plane": {"depth": -1.0}}}, "environment.plane.depth must be >= 0"),
        ({"controller": {"nullspace": {"gain": 1.0}}}, "unknown key 'controller.nullspace.gain'"),
    ],
)
def test_bad_arm_keys_are_refused(scenario_file, changes: dict, pattern: str) -> None:
    with pytest.raises(pinforce.ScenarioError, match=pattern):
        pinforce.load_scenario(scenario_file(changes))


def test_a_segment_against_a_line_wall_on_planar3(scenario_file) -> None:
    path = scenario_file(
        {
            "trajectory": {"type": "segment", "start": [0.5, 0.3], "end": [0.7, 0.3]},
            "environment": {"type": "plane", "plane": {"point": [0.0, 0.3], "normal": [0.0, -1.0]}},
            "simulation": {"duration": 0.5},
        }
    )
    setup = pinforce.build(pinforce.load_scenario(path))
    assert isinstance(setup.loop.trajectory, pinforce.Segment)
    np.testing.assert_allclose(setup.loop.trajectory.start, [0.5, 0.305])  # 5 mm into the ceiling
    result = pinforce.run_simulation(setup)
    assert result.status == "completed" and result.force_magnitude[-1] > 0.0


def test_circular_wall_needs_a_2d_circle(scenario_file) -> None:
    path = scenario_file({"trajectory": {"type": "segment", "start": [0.5, 0.3], "end": [0.7, 0.3]}})
    with pytest.raises(pinforce.PinforceError, match="circular wall around a 2-D circle"):
        pinforce.build(pinforce.load_scenario(path))


def test_paper_scenario_has_no_posture_term() -> None:
    setup = pinforce.build(pinforce.load_scenario(ROOT / "examples" / "scenarios" / "paper.toml"))
    assert isinstance(setup.loop.controller, pinforce.RobustTrackingController)
    assert setup.robot.source is not None and setup.robot.source.urdf == str(PLANAR3)
