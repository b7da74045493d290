"""Scenario files: every key checked at load, each bad input refused in one line naming its dotted key."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import pinforce
from helpers import PAPER, ROOT, dump_toml, paper_table
from pinforce.scenario.build import load_robot
from pinforce.scenario.load import Typed, parse_scenario

SHIPPED = sorted((ROOT / "examples" / "scenarios").glob("*.toml"))
CONTROLLER_TYPES = ["force-position", "impedance", "pd", "robust", "sliding-mode"]
WALL_KEYS = ["Ke", "delta_Ke", "center", "radius", "depth", "damping", "friction", "slip_velocity"]


def _refused(overrides: dict[str, Any], path: Path = PAPER) -> str:
    """The message of the ScenarioError that loading with these overrides raises; checked to be one line."""
    with pytest.raises(pinforce.ScenarioError) as info:
        pinforce.load_scenario(path, overrides=overrides)
    message = str(info.value)
    print(message)
    assert "\n" not in message and message.startswith(f"scenario {path}: ")
    return message


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_scenario_loads(path: Path) -> None:
    scenario = pinforce.load_scenario(path)
    assert scenario.name == path.stem and scenario.path == path and scenario.overrides == {}
    for kind, registry in (
        ("trajectory", pinforce.TRAJECTORIES),
        ("controller", pinforce.CONTROLLERS),
        ("environment", pinforce.ENVIRONMENTS),
    ):
        typed = getattr(scenario, kind)
        assert isinstance(typed, Typed) and registry.get(typed.name) is typed.cls
        assert set(typed.params) == {
            key.name for key in typed.cls.KEYS
        }  # every declared key, defaults filled
    for table in (scenario.robot, scenario.simulation, scenario.uncertainty, scenario.nullspace):
        assert isinstance(table, pinforce.Params)


def test_the_paper_scenario_as_loaded() -> None:
    s = pinforce.load_scenario(PAPER)
    assert (s.trajectory.name, s.controller.name, s.environment.name) == ("circle", "robust", "wall")
    assert s.trajectory.cls is pinforce.CircleArc and s.environment.cls is pinforce.CircularWall
    assert s.controller.params.Kp == [300.0, 500.0] and s.controller.params["K"] == 30.0
    assert s.environment.params.depth == 0.05 and s.environment.params.center is None  # the circle's
    assert s.simulation.duration == 1.5 and s.simulation.dt == 5e-4 and s.simulation.integrator == "rk4"
    assert s.nullspace.enabled is False and s.uncertainty.mass_scale == 1.0
    assert s.robot.urdf == "../../robots/planar3/planar3.urdf" and s.folder == PAPER.parent
    assert s.resolve(s.robot.urdf).resolve() == (ROOT / "robots" / "planar3" / "planar3.urdf")


def test_the_tables_are_read_only() -> None:
    """Params cannot be changed in place: a change goes through overrides, and is checked."""
    scenario = pinforce.load_scenario(PAPER)
    with pytest.raises(AttributeError):
        scenario.controller.name = "impedance"  # type: ignore[misc]
    with pytest.raises(TypeError):
        scenario.simulation["duration"] = 0.5  # type: ignore[index]
    raised = False
    try:
        scenario.simulation.duration = 0.5
    except AttributeError:
        raised = True
    sim = scenario.simulation
    assert sim.duration == sim["duration"] == 1.5, (
        f"Params took an attribute assignment: .duration reads {sim.duration}, ['duration'] {sim['duration']}"
    )
    assert raised, "assigning an attribute of Params must raise AttributeError (change values by overrides)"


@pytest.mark.parametrize("kind", CONTROLLER_TYPES)
def test_a_key_of_another_controller_type_is_tolerated(kind: str) -> None:
    """paper.toml holds law (8)'s Lambda, K and C: another type loads from it and drops them."""
    scenario = pinforce.load_scenario(PAPER, overrides={"controller.type": kind})
    declared = {key.name for key in scenario.controller.cls.KEYS}
    assert scenario.controller.name == kind and set(scenario.controller.params) == declared
    assert pinforce.CONTROLLERS.names() == CONTROLLER_TYPES


def test_keys_of_other_environment_types_are_tolerated_but_not_unknown_ones() -> None:
    scenario = pinforce.load_scenario(PAPER, environment="paper-model")  # depth, damping, ... belong to walls
    assert set(scenario.environment.params) == {"Ke", "delta_Ke"}
    message = _refused({"controller.type": "impedance", "controller.phi": 0.1})
    assert "unknown key 'controller.phi'; the keys allowed in [controller] are: " in message
    assert (
        "Kp, Kv, inertia, force_feedback, Kp_rot, Kv_rot, inertia_rot, nullspace" in message
    )  # its own keys


def test_a_urdf_of_example_robot_data_is_named_without_a_machine_path() -> None:
    """``urdf = "example-robot-data:PATH"`` is PATH in the installed example-robot-data's robots
    folder, meshes found from there; a PATH with no file is refused at load, in one line."""
    path = ROOT / "examples" / "scenarios" / "kinova_table_pose.toml"
    scenario = pinforce.load_scenario(path)
    assert scenario.robot.urdf == "example-robot-data:kinova_description/robots/kinova.urdf"
    urdf = scenario.resolve(scenario.robot.urdf)
    assert urdf.is_file() and urdf.parts[-5:] == (
        "example-robot-data",
        "robots",
        "kinova_description",
        "robots",
        "kinova.urdf",
    )
    robot = load_robot(scenario)
    assert robot.n == 6 and robot.source is not None and Path(robot.source.urdf) == urdf
    assert robot.source.describe()["robot_missing_meshes"] == []  # package://example-robot-data/... found
    for missing in ("kinova_description/robots/nope.urdf", "../robots/kinova.urdf", ""):
        message = _refused({"robot.urdf": f"example-robot-data:{missing}"}, path)
        assert f"'example-robot-data:{missing}' is not a file of the installed example-robot-data" in message


def test_an_unknown_key_is_refused_listing_the_allowed_ones() -> None:
    message = _refused({"environment.stiffness": 1.0})
    _, _, allowed = message.partition(
        "unknown key 'environment.stiffness'; the keys allowed in [environment] are: "
    )
    assert allowed and allowed.split(", ") == WALL_KEYS


@pytest.mark.parametrize(
    ("overrides", "fragments"),
    [
        (
            {"colour": "red"},
            ["unknown key 'colour'; the keys allowed at the top level are: name, description"],
        ),
        ({"simulation.durations": 1.0}, ["unknown key 'simulation.durations'", "duration, dt, integrator"]),
        ({"robot.frame": "tip"}, ["unknown key 'robot.frame'", "urdf, name, mjcf, end_effector"]),
        ({"uncertainty.noise": 0.1}, ["unknown key 'uncertainty.noise'", "noise_q, noise_v"]),
        ({"controller.nullspace.gain": 1.0}, ["unknown key 'controller.nullspace.gain'", "enabled, posture"]),
        # The old subtables are gone: their keys are flat in [controller] and [environment].
        ({"controller.sliding_mode": {"phi": 0.1}}, ["unknown key 'controller.sliding_mode'"]),
        ({"environment.wall": {"friction": 0.3}}, ["unknown key 'environment.wall'"]),
        ({"environment.plane": {"depth": 0.01}}, ["unknown key 'environment.plane'"]),
        ({"trajectory.colour": "red"}, ["unknown key 'trajectory.colour'", "center, radius"]),
    ],
    ids=lambda v: next(iter(v)) if isinstance(v, dict) else None,
)
def test_unknown_keys_are_refused(overrides: dict[str, Any], fragments: list[str]) -> None:
    message = _refused(overrides)
    for fragment in fragments:
        assert fragment in message


@pytest.mark.parametrize(
    ("kind", "name", "registered"),
    [
        ("controller", "lqr", CONTROLLER_TYPES),
        ("environment", "sponge", ["none", "paper-model", "paper-model-step", "plane", "wall"]),
        ("trajectory", "spiral", ["circle", "circle3d", "point", "segment"]),
    ],
)
def test_an_unknown_type_is_refused_listing_the_registered_ones(
    kind: str, name: str, registered: list[str]
) -> None:
    message = _refused({f"{kind}.type": name})
    assert f"unknown {kind} type '{name}'; the registered ones are: {', '.join(registered)}" in message
    assert "'module:Class'" in message


def _plugin(tmp_path: Path, module: str, source: str) -> Path:
    """A scenario in tmp_path beside a module of the user's own."""
    (tmp_path / f"{module}.py").write_text(source)
    path = tmp_path / "scenario.toml"
    path.write_text(dump_toml(paper_table()) + "\n")
    return path


def test_a_module_that_does_not_import_is_named(tmp_path: Path) -> None:
    path = _plugin(tmp_path, "broken_law_a", "import no_such_package_of_pinforce\n")
    message = _refused({"controller.type": "broken_law_a:Law"}, path)
    assert "controller type 'broken_law_a:Law': module 'broken_law_a' does not import" in message
    assert "ModuleNotFoundError" in message and str(tmp_path) in message
    message = _refused({"controller.type": "no_such_module_anywhere:Law"}, path)
    assert "module 'no_such_module_anywhere' does not import" in message


def test_a_class_that_is_missing_or_not_a_controller_is_named(tmp_path: Path) -> None:
    path = _plugin(tmp_path, "half_law_b", "class NotALaw:\n    title = 'x'\n")
    assert "module 'half_law_b' has no 'Law'" in _refused({"controller.type": "half_law_b:Law"}, path)
    message = _refused({"controller.type": "half_law_b:NotALaw"}, path)
    assert (
        "controller type 'half_law_b:NotALaw'" in message
        and "not a subclass of pinforce's Controller" in message
    )
    assert "is not of the form 'module:Class'" in _refused({"controller.type": "half_law_b:"}, path)


JOINT_DAMPING = '''
import pinforce
from pinforce.schema import Key


class JointDamping(pinforce.Controller):
    """U = G − D q̇: a law of the user's own, loaded as "module:Class"."""

    title = "joint damping"
    KEYS = (Key("D", "number", 1.0, "N·m·s/rad", "joint damping", minimum=0.0),)

    def __init__(self, D):
        self.D = D

    @classmethod
    def from_params(cls, params, context):
        return cls(params.D)

    def compute(self, state, ref):
        return pinforce.ControlOutput(state.G - self.D * state.v, ())
'''


def test_a_class_of_the_users_own_loads_builds_and_runs(tmp_path: Path) -> None:
    path = _plugin(tmp_path, "joint_damping_c", JOINT_DAMPING)
    overrides = {
        "controller.type": "joint_damping_c:JointDamping",
        "controller.D": 2.0,
        "simulation.duration": 0.1,
    }
    scenario = pinforce.load_scenario(path, overrides=overrides)
    assert scenario.controller.cls.__name__ == "JointDamping" and scenario.controller.params.D == 2.0
    setup = pinforce.build(scenario)
    assert setup.preconditions == [] and setup.lyapunov is None
    result = pinforce.run_simulation(setup)
    assert (
        result.status == "completed"
        and result.terms == {}
        and result.summary()["controller_title"] == "joint damping"
    )
    assert "unknown key 'controller.E'" in _refused({**overrides, "controller.E": 1.0}, path)


@pytest.mark.parametrize(
    ("overrides", "fragments"),
    [
        (
            {"simulation.duration": 0.1, "simulation.dt": 3e-4},
            ["simulation.duration 0.1 s is not a whole number of steps of dt = 0.0003 s"],
        ),
        (
            {"simulation.control_period": 7e-4},
            ["simulation.control_period 0.0007 s is not a whole number of steps of dt = 0.0005 s"],
        ),
        ({"simulation.dt": 0.0}, ["simulation.dt must be "]),
        ({"simulation.duration": -1.0}, ["simulation.duration must be > 0"]),
        (
            {"uncertainty.noise_q": -1e-4, "simulation.control_period": 1e-3},
            ["uncertainty.noise_q must be >= 0 rad, got -0.0001"],
        ),
        (
            {"uncertainty.noise_v": -1.0, "simulation.control_period": 1e-3},
            ["uncertainty.noise_v must be >= 0"],
        ),
        (
            {"uncertainty.delay_steps": 1},
            ["delay act at control instants", "set simulation.control_period > 0"],
        ),
        (
            {"uncertainty.noise_q": 1e-4},
            ["noise and delay act at control instants", "simulation.control_period"],
        ),
        ({"uncertainty.delay_steps": 1.5}, ["uncertainty.delay_steps must be a whole number, got 1.5"]),
        (
            {"uncertainty.torque_limit": 40.0, "uncertainty.use_effort_limits": True},
            ["give uncertainty.torque_limit or use_effort_limits, not both"],
        ),
        ({"uncertainty.mass_scale": 0.0}, ["uncertainty.mass_scale must be > 0"]),
        ({"robot.task_axes": "xq"}, ["robot.task_axes 'xq' is not valid", "distinct letters among x, y, z"]),
        ({"robot.task_axes": "xx"}, ["robot.task_axes 'xx' is not valid"]),
        ({"robot.name": "ur5"}, ["[robot] has both 'urdf' and 'name'; keep one"]),
        ({"robot.urdf": ""}, ["[robot] needs exactly one of 'urdf'", "'name'"]),
        ({"robot.ik_max_iterations": 2.5}, ["robot.ik_max_iterations must be a whole number"]),
        ({"robot.package_dirs": [1]}, ["robot.package_dirs must be a list of strings"]),
        ({"robot.start_posture": [0.1, "a"]}, ["robot.start_posture must be a list of numbers"]),
        (
            {"simulation.integrator": "leapfrog"},
            ["simulation.integrator must be one of rk4, euler, got 'leapfrog'"],
        ),
        ({"simulation.allow_unstable": 1}, ["simulation.allow_unstable must be true or false, got 1"]),
        ({"environment.friction": "rough"}, ["environment.friction must be a number, got 'rough'"]),
        ({"environment.friction": -0.2}, ["environment.friction must be >= 0, got -0.2"]),
        ({"environment.slip_velocity": 0.0}, ["environment.slip_velocity must be > 0"]),
        ({"environment.depth": -1.0}, ["environment.depth must be >= 0"]),
        ({"environment.type": "plane"}, ["missing key 'environment.point'"]),
        ({"controller.Kv": 0.0}, ["controller.Kv must be > 0"]),
        (
            {"controller.Kv": [[1.0, 2.0], [2.0, 1.0]]},
            ["controller.Kv must be > 0", "smallest eigenvalue is -1"],
        ),
        ({"controller.Kp": [[1.0, 2.0], [3.0, 4.0]]}, ["controller.Kp must be a symmetric matrix"]),
        ({"controller.Kp": "stiff"}, ["controller.Kp must be a number, a list of numbers or a matrix"]),
        ({"controller.type": 3}, ["controller.type must be a string, got 3"]),
        ({"name": 3}, ["name must be a string, got 3"]),
        ({"controller": 3}, ["controller must be a table [controller], got 3"]),
    ],
    ids=lambda v: ",".join(v) if isinstance(v, dict) else None,
)
def test_bad_values_are_refused_at_load_naming_the_key(
    overrides: dict[str, Any], fragments: list[str]
) -> None:
    message = _refused(overrides)
    for fragment in fragments:
        assert fragment in message


def test_a_missing_key_or_table_is_named(scenario_file, tmp_path: Path) -> None:
    path = scenario_file()
    path.write_text(path.read_text().replace('end_effector = "tip"\n', ""))
    with pytest.raises(pinforce.ScenarioError, match=r"missing key 'robot\.end_effector'"):
        pinforce.load_scenario(path)
    table = paper_table()
    del table["controller"]
    with pytest.raises(pinforce.ScenarioError, match=r"missing table \[controller\]"):
        parse_scenario(table, tmp_path / "x.toml")
    table = paper_table()
    del table["controller"]["Kp"]
    with pytest.raises(
        pinforce.ScenarioError, match=r"missing key 'controller\.Kp' \(task-space stiffness\)"
    ):
        parse_scenario(table, tmp_path / "x.toml")


def test_a_missing_or_malformed_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(pinforce.ScenarioError, match=r"scenario file not found: .*nowhere\.toml"):
        pinforce.load_scenario(tmp_path / "nowhere.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\n")
    with pytest.raises(pinforce.ScenarioError, match=r"scenario file .*bad\.toml is not valid TOML"):
        pinforce.load_scenario(bad)


def test_overrides_change_the_scenario_and_are_checked(scenario_file) -> None:
    path = scenario_file()
    scenario = pinforce.load_scenario(path, overrides={"controller.Kp": [400.0, 600.0]})
    assert scenario.controller.params.Kp == [400.0, 600.0]
    assert scenario.overrides == {"controller.Kp": [400.0, 600.0]}
    changed = pinforce.load_scenario(path, environment="paper-model", overrides={"simulation.duration": 0.5})
    assert changed.environment.name == "paper-model" and changed.simulation.duration == 0.5
    assert changed.overrides == {"simulation.duration": 0.5, "environment.type": "paper-model"}
    with pytest.raises(pinforce.ScenarioError, match=r"unknown key 'trajectory\.colour'"):
        pinforce.load_scenario(path, overrides={"trajectory.colour": "red"})
    with pytest.raises(pinforce.ScenarioError, match="'name' is a value, not a table"):
        pinforce.load_scenario(path, overrides={"name.first": "x"})


def test_parse_scenario_checks_a_table_as_if_read_from_a_file(tmp_path: Path) -> None:
    table = paper_table()
    scenario = parse_scenario(table, tmp_path / "sub" / "mine.toml")
    assert scenario.name == "paper" and scenario.folder == tmp_path / "sub"
    del table["name"]
    assert parse_scenario(table, tmp_path / "mine.toml").name == "mine"  # the file's stem by default
    table["controller"]["Kp"] = -1.0
    with pytest.raises(pinforce.ScenarioError, match=r"controller\.Kp must be >= 0"):
        parse_scenario(table, tmp_path / "mine.toml")


UR5_POSE = ROOT / "examples" / "scenarios" / "ur5_table_pose.toml"
UR5 = ROOT / "examples" / "scenarios" / "ur5_table.toml"


@pytest.mark.parametrize(
    ("path", "overrides", "words"),
    [
        (UR5_POSE, {"robot.rotation_axes": "xq"}, "robot.rotation_axes 'xq' is not valid"),
        (UR5_POSE, {"robot.task_axes": "xz"}, "needs the whole position: set robot.task_axes = 'xyz'"),
        (UR5_POSE, {"trajectory.orientation.roll_deg": 3.0}, "unknown key 'trajectory.orientation.roll_deg'"),
        (UR5_POSE, {"trajectory.orientation.tilt_axis": [1.0, 0.0]}, "tilt_axis"),
        (UR5, {"trajectory.orientation.tilt_deg": 20.0}, "[trajectory.orientation] is the tool's"),
    ],
)
def test_a_pose_task_with_wrong_keys_is_refused_at_load(path, overrides, words) -> None:
    assert words in _refused(overrides, path)
