"""Scenario files: every key checked, the paper's values, the wall built around the circle."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAPER

import pinforce


def test_paper_scenario_has_the_papers_values() -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER))
    gains = setup.loop.controller.gains
    np.testing.assert_array_equal(np.diag(gains.Kp), [300, 500])
    np.testing.assert_array_equal(np.diag(gains.Kv), [200, 350])
    np.testing.assert_array_equal(np.diag(gains.Lambda), [10, 10])
    assert gains.K == 30 and list(gains.C) == [1, 1]
    np.testing.assert_array_equal(np.diag(setup.environment.Ke), [100, 100])
    np.testing.assert_array_equal(np.diag(setup.environment.delta_Ke), [20, 50])
    assert setup.scenario.simulation.duration == 1.5


def test_wall_lies_on_the_circle_and_the_reference_presses_into_it() -> None:
    wall_setup = pinforce.build(pinforce.load_scenario(PAPER, environment="wall"))
    wall = wall_setup.environment
    assert isinstance(wall, pinforce.CircularWall) and wall.radius == 0.76
    assert wall_setup.loop.trajectory.radius == pytest.approx(0.76 + 0.05)
    model_setup = pinforce.build(pinforce.load_scenario(PAPER, environment="paper-model"))
    assert isinstance(model_setup.environment, pinforce.PaperForceModel)
    assert model_setup.loop.trajectory.radius == 0.76


def test_missing_key_is_named(scenario_file) -> None:
    path = scenario_file()
    text = path.read_text().replace('end_effector = "tip"\n', "")
    path.write_text(text)
    with pytest.raises(pinforce.ScenarioError, match=r"missing key 'robot\.end_effector'"):
        pinforce.load_scenario(path)


@pytest.mark.parametrize(
    "changes, pattern",
    [
        ({"colour": "red"}, "unknown key 'colour'"),
        ({"environment": {"type": "sponge"}}, "unknown environment type 'sponge'"),
        ({"simulation": {"integrator": "leapfrog"}}, "unknown integrator 'leapfrog'"),
        ({"robot": {"start_posture": [0.1, "a"]}}, "robot.start_posture must be a list of numbers"),
        ({"simulation": {"allow_unstable": 1}}, "must be true or false"),
        ({"environment": {"wall": {"friction": "rough"}}}, "environment.wall.friction must be a number"),
        ({"environment": {"plane": {"friction": -0.2}}}, "environment.plane.friction must be >= 0"),
        ({"environment": {"wall": {"slip_velocity": 0.0}}}, "environment.wall.slip_velocity must be > 0"),
    ],
)
def test_bad_scenarios_are_refused(scenario_file, changes: dict, pattern: str) -> None:
    with pytest.raises(pinforce.ScenarioError, match=pattern):
        pinforce.load_scenario(scenario_file(changes))


def test_start_posture_of_the_wrong_size(scenario_file) -> None:
    with pytest.raises(pinforce.ScenarioError, match="start_posture has 2 entries"):
        pinforce.build(pinforce.load_scenario(scenario_file({"robot": {"start_posture": [0.1, 0.2]}})))


@pytest.mark.parametrize(
    "kind, expected",
    [
        ("robust", "RobustTrackingController"),
        ("pd", "RobustTrackingController"),
        ("impedance", "ImpedanceController"),
        ("sliding-mode", "SlidingModeController"),
        ("force-position", "ForcePositionController"),
    ],
)
def test_every_controller_type_builds(scenario_file, kind: str, expected: str) -> None:
    setup = pinforce.build(pinforce.load_scenario(scenario_file({"controller": {"type": kind}})))
    assert type(setup.loop.controller).__name__ == expected
    if kind == "pd":
        assert setup.loop.controller.gains.K == 0.0


def test_unknown_controller_and_keys_of_the_new_tables_are_refused(scenario_file) -> None:
    with pytest.raises(pinforce.ScenarioError, match="unknown controller type 'lqr'; known: robust, pd"):
        pinforce.load_scenario(scenario_file({"controller": {"type": "lqr"}}))
    with pytest.raises(pinforce.ScenarioError, match=r"unknown key 'controller\.sliding_mode\.phi'"):
        pinforce.load_scenario(scenario_file({"controller": {"sliding_mode": {"phi": 0.1}}}))
    with pytest.raises(pinforce.ScenarioError, match=r"unknown key 'uncertainty\.noise'"):
        pinforce.load_scenario(scenario_file({"uncertainty": {"noise": 0.1}}))
    with pytest.raises(pinforce.ScenarioError, match="delay_steps must be a whole number"):
        pinforce.load_scenario(scenario_file({"uncertainty": {"delay_steps": 1.5}}))


def test_overrides_change_the_scenario_and_are_checked(scenario_file) -> None:
    path = scenario_file()
    scenario = pinforce.load_scenario(path, overrides={"controller.Kp": [400.0, 600.0]})
    assert scenario.controller.Kp == [400.0, 600.0]
    assert scenario.overrides == {"controller.Kp": [400.0, 600.0]}
    with pytest.raises(pinforce.ScenarioError, match=r"unknown key 'trajectory\.colour'"):
        pinforce.load_scenario(path, overrides={"trajectory.colour": "red"})
    with pytest.raises(pinforce.ScenarioError, match="'name' is a value, not a table"):
        pinforce.load_scenario(path, overrides={"name.first": "x"})
