"""Building a run from a scenario: the paper's objects, walls around the trajectory, the reference pressed
into them, the law's own preconditions, and the decorators in their order."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import PAPER, PLANAR3, ROOT
from pinforce.control.uncertainty import Delayed, ModelGravity, NoisyMeasurement, Saturated
from pinforce.scenario.build import load_robot, torque_limits

SCENARIOS = ROOT / "examples" / "scenarios"
UR5 = SCENARIOS / "ur5_table.toml"
README = {"controller.type": "impedance", "environment.delta_Ke": [200, 400]}  # the README's --set example


def _build(path=PAPER, allow_unstable: bool = False, **overrides) -> pinforce.Setup:
    return pinforce.build(pinforce.load_scenario(path, overrides=overrides), allow_unstable=allow_unstable)


def test_paper_scenario_has_the_papers_values() -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER))
    assert isinstance(setup.controller, pinforce.RobustTrackingController)  # no decorator in the paper
    gains = setup.controller.gains
    np.testing.assert_array_equal(np.diag(gains.Kp), [300, 500])
    np.testing.assert_array_equal(np.diag(gains.Kv), [200, 350])
    np.testing.assert_array_equal(np.diag(gains.Lambda), [10, 10])
    assert gains.K == 30 and list(gains.C) == [1, 1]
    np.testing.assert_array_equal(np.diag(setup.environment.Ke), [100, 100])
    np.testing.assert_array_equal(np.diag(setup.environment.delta_Ke), [20, 50])
    assert setup.scenario.simulation.duration == 1.5
    assert setup.robot.source is not None and setup.robot.source.urdf == str(PLANAR3)
    assert setup.robot.task_axes == "xz" and setup.robot.n == 3 and setup.robot.p == 2
    np.testing.assert_allclose(
        setup.robot.position(setup.q0), setup.loop.trajectory.sample(0.0).Xd, atol=1e-9
    )
    (condition,) = setup.preconditions
    assert condition.key == "condition_10" and condition.holds and condition.margin == 180.0
    assert isinstance(setup.lyapunov, pinforce.Lyapunov)
    np.testing.assert_array_equal(setup.lyapunov.K1, np.diag([180.0, 350.0]))


def test_the_wall_lies_on_the_circle_and_the_reference_presses_into_it() -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, environment="wall"))
    wall = setup.environment
    assert isinstance(wall, pinforce.CircularWall) and wall.radius == 0.76
    np.testing.assert_array_equal(wall.center, [0.0, 0.0])
    pressed = setup.loop.trajectory
    assert isinstance(pressed, pinforce.RadialOffset) and isinstance(pressed.inner, pinforce.CircleArc)
    center, radius = pressed.circle()
    np.testing.assert_array_equal(center, [0.0, 0.0])
    assert radius == pytest.approx(0.76 + 0.05)
    model = pinforce.build(pinforce.load_scenario(PAPER, environment="paper-model"))
    assert isinstance(model.environment, pinforce.PaperForceModel)
    assert isinstance(model.loop.trajectory, pinforce.CircleArc) and model.loop.trajectory.radius == 0.76


@pytest.mark.parametrize(
    ("path", "depth"), [(PAPER, 0.05), (UR5, 0.006), (SCENARIOS / "double_pendulum_segment.toml", 0.004)]
)
def test_the_pressed_reference_lies_depth_beyond_the_wall(path, depth: float) -> None:
    setup = pinforce.build(pinforce.load_scenario(path))
    wall, pressed = setup.environment, setup.loop.trajectory
    assert wall.depth == depth
    t = np.linspace(0.0, pressed.duration + 0.5, 41)
    Xd = np.array([pressed.sample(s).Xd for s in t])
    np.testing.assert_allclose(wall.penetration(Xd), depth, rtol=0, atol=1e-12)
    given = np.array([pressed.inner.sample(s).Xd for s in t])  # the trajectory as the scenario gives it
    np.testing.assert_allclose(wall.penetration(given), 0.0, atol=1e-12)  # lies on the surface


def test_the_circular_walls_centre_and_radius_default_to_the_circle_and_can_be_set() -> None:
    moved = _build(**{"trajectory.center": [0.02, 0.01], "trajectory.radius": 0.7})
    np.testing.assert_array_equal(moved.environment.center, [0.02, 0.01])
    assert moved.environment.radius == 0.7
    own = _build(**{"environment.center": [0.0, 0.02], "environment.radius": 0.75})
    wall = own.environment
    np.testing.assert_array_equal(wall.center, [0.0, 0.02])
    assert wall.radius == 0.75 and wall.to_params()["center"] == [0.0, 0.02]
    # The reference is pressed radially about the wall's centre, `depth` further out than the given one.
    t = np.linspace(0.0, 1.5, 16)
    given = np.array([own.loop.trajectory.inner.sample(s).Xd for s in t])
    pressed = np.array([own.loop.trajectory.sample(s).Xd for s in t])
    np.testing.assert_allclose(
        wall.penetration(pressed), np.linalg.norm(given - wall.center, axis=1) + 0.05 - 0.75, atol=1e-12
    )


def test_a_circular_wall_needs_a_circle_or_its_own_centre_and_radius() -> None:
    segment = {"trajectory.type": "segment", "trajectory.start": [0.5, 0.3], "trajectory.end": [0.7, 0.3]}
    with pytest.raises(
        pinforce.PinforceError,
        match=r"give environment\.center and environment\.radius: the trajectory 'segment' lies on no circle",
    ):
        _build(**segment)
    setup = _build(**segment, **{"environment.center": [0.6, 0.0], "environment.radius": 0.28})
    assert isinstance(setup.loop.trajectory, pinforce.RadialOffset)
    np.testing.assert_allclose(
        setup.loop.trajectory.sample(0.0).Xd, [0.5, 0.3] + 0.05 * np.array([-0.1, 0.3]) / np.hypot(0.1, 0.3)
    )


def test_a_circular_wall_needs_a_2d_task_space() -> None:
    with pytest.raises(
        pinforce.PinforceError, match="environment 'wall' is the circular wall of a 2-D task space"
    ):
        _build(UR5, **{"environment.type": "wall"})


def test_a_segment_against_a_line_wall_on_planar3() -> None:
    setup = _build(
        **{
            "trajectory.type": "segment",
            "trajectory.start": [0.5, 0.3],
            "trajectory.end": [0.7, 0.3],
            "environment.type": "plane",
            "environment.point": [0.0, 0.3],
            "environment.normal": [0.0, -1.0],
            "environment.depth": 0.005,  # paper.toml's 5 cm, flat in [environment], would serve the plane too
            "simulation.duration": 0.5,
        }
    )
    pressed = setup.loop.trajectory
    assert isinstance(pressed, pinforce.Shifted) and isinstance(pressed.inner, pinforce.Segment)
    np.testing.assert_allclose(pressed.inner.start, [0.5, 0.3])
    np.testing.assert_allclose(pressed.sample(0.0).Xd, [0.5, 0.305])  # 5 mm into the ceiling
    result = pinforce.run_simulation(setup)
    assert result.status == "completed" and result.force_magnitude[-1] > 0.0


def test_ur5_scenario_builds_what_it_says() -> None:
    setup = pinforce.build(pinforce.load_scenario(UR5))
    assert setup.robot.name == "ur5" and setup.robot.p == 3
    assert isinstance(setup.controller, pinforce.NullSpacePosture)
    assert isinstance(setup.controller.inner, pinforce.RobustTrackingController)
    np.testing.assert_array_equal(setup.controller.posture, setup.q0)
    wall, pressed = setup.environment, setup.loop.trajectory
    assert isinstance(wall, pinforce.PlaneWall) and wall.normal_stiffness == 1500.0
    assert isinstance(pressed, pinforce.Shifted) and isinstance(pressed.inner, pinforce.Circle3D)
    assert pressed.inner.radius == 0.15
    # The reference lies depth = 6 mm inside the table; the circle itself is on it.
    np.testing.assert_allclose(pressed.inner.center, [0.45, 0.11, 0.15])
    center, radius = pressed.circle()
    np.testing.assert_allclose(center, [0.45, 0.11, 0.15 - 0.006])
    assert radius == 0.15
    np.testing.assert_allclose(pressed.plane().origin, [0.45, 0.11, 0.15 - 0.006])
    np.testing.assert_allclose(setup.robot.position(setup.q0), pressed.sample(0.0).Xd, atol=1e-9)
    (condition,) = setup.preconditions
    assert condition.holds and condition.margin == 800.0


@pytest.mark.parametrize(
    ("kind", "expected", "lyapunov_K"),
    [
        ("robust", pinforce.RobustTrackingController, 30.0),
        ("pd", pinforce.PDController, 0.0),  # law (8) with K = 0
        ("impedance", pinforce.ImpedanceController, None),
        ("sliding-mode", pinforce.SlidingModeController, None),
        ("force-position", pinforce.ForcePositionController, None),
    ],
)
def test_every_controller_type_builds_with_its_own_preconditions(kind: str, expected, lyapunov_K) -> None:
    setup = _build(**{"controller.type": kind})
    assert type(setup.controller) is expected and setup.controller.type_name == kind
    if lyapunov_K is None:
        assert setup.lyapunov is None and setup.preconditions == []  # none against a passive wall
    else:
        assert setup.lyapunov.K == lyapunov_K
        assert [c.key for c in setup.preconditions] == ["condition_10"]


def test_the_readme_example_builds_and_runs() -> None:
    """--set controller.type=impedance --set 'environment.delta_Ke=[200, 400]': a wall is passive,
    impedance control needs nothing of its stiffness."""
    setup = _build(**README, **{"simulation.duration": 0.3})
    assert isinstance(setup.controller, pinforce.ImpedanceController) and setup.preconditions == []
    np.testing.assert_array_equal(setup.environment.delta_Ke, np.diag([200.0, 400.0]))
    result = pinforce.run_simulation(setup)
    assert result.status == "completed" and result.force_magnitude.max() > 0.0


def test_law_8_with_the_readmes_stiffness_breaks_condition_10() -> None:
    """Kp − Ke − ΔKe = diag(300 − 100 − 200, 500 − 100 − 400) = 0: not positive definite."""
    overrides = {"environment.delta_Ke": [200, 400], "simulation.duration": 0.3}
    with pytest.raises(pinforce.UnstableGains) as info:
        _build(**overrides)
    message = str(info.value)
    assert message.startswith("condition (10) is broken: eigenvalues of Kp - Ke - dKe = [0, 0]")
    assert "raise Kp or pass --allow-unstable" in message and "\n" not in message
    for setup in (
        _build(allow_unstable=True, **overrides),
        _build(**overrides, **{"simulation.allow_unstable": True}),
    ):
        (condition,) = setup.preconditions
        assert condition.key == "condition_10" and not condition.holds and condition.margin == 0.0
        assert pinforce.run_simulation(setup).status == "completed"


def test_impedance_under_model_7_has_its_own_condition() -> None:
    """Under force model (7) the closed loop is Md ë + Dd ė + (Kd − Ke − ΔKe) e = 0."""
    overrides = {**README, "environment.type": "paper-model"}
    with pytest.raises(pinforce.UnstableGains) as info:
        _build(**overrides)
    message = str(info.value)
    assert message.startswith("the impedance condition Kd - Ke - dKe > 0 is broken")
    assert "condition (10)" not in message and "raise Kp (the target stiffness Kd)" in message
    (condition,) = _build(allow_unstable=True, **overrides).preconditions
    assert condition.key == "impedance_stiffness" and not condition.holds
    holds = _build(**{"controller.type": "impedance", "environment.type": "paper-model"})
    assert holds.preconditions[0].holds and holds.preconditions[0].margin == 180.0  # the paper's ΔKe


def test_the_decorators_wrap_the_law_in_their_order() -> None:
    overrides = {
        "uncertainty.mass_scale": 1.1,
        "uncertainty.noise_q": 1e-4,
        "uncertainty.delay_steps": 1,
        "uncertainty.torque_limit": 40.0,
        "simulation.control_period": 5e-4,  # 1 kHz with a period's delay diverges: the preflight refuses it
    }
    setup = _build(SCENARIOS / "paper_nullspace.toml", **overrides)
    chain, controller = [], setup.controller
    while True:
        chain.append(type(controller))
        if not hasattr(controller, "inner"):
            break
        controller = controller.inner
    assert chain == [
        Saturated,
        Delayed,
        NoisyMeasurement,
        pinforce.NullSpacePosture,
        ModelGravity,
        pinforce.RobustTrackingController,
    ]
    assert setup.controller.label == "law (8) with the null-space posture term, saturated"
    assert [t.name for t in setup.controller.terms] == ["U_pd", "U_robust", "sigma", "U_null"]
    np.testing.assert_array_equal(setup.controller.torque_limits(), [40.0, 40.0, 40.0])
    assert [c.key for c in setup.preconditions] == ["condition_10"] and setup.lyapunov is not None
    assert type(_build(SCENARIOS / "paper_nullspace.toml").controller) is pinforce.NullSpacePosture


def test_torque_limits_from_the_scenario() -> None:
    paper = pinforce.load_scenario(PAPER)
    robot = load_robot(paper)
    assert torque_limits(paper, robot) is None and _build().controller.torque_limits() is None
    fixed = pinforce.load_scenario(PAPER, overrides={"uncertainty.torque_limit": 15.0})
    np.testing.assert_array_equal(torque_limits(fixed, robot), [15.0, 15.0, 15.0])
    urdf = pinforce.load_scenario(PAPER, overrides={"uncertainty.use_effort_limits": True})
    np.testing.assert_array_equal(torque_limits(urdf, robot), robot.effort_limit)
    np.testing.assert_array_equal(pinforce.build(urdf).controller.torque_limits(), robot.effort_limit)


def test_the_robot_comes_from_its_urdf_or_the_catalogue() -> None:
    planar3 = load_robot(pinforce.load_scenario(PAPER))
    assert planar3.source.urdf == str(PLANAR3) and planar3.end_effector == "tip" and planar3.task_axes == "xz"
    ur5 = load_robot(pinforce.load_scenario(UR5))
    assert ur5.name == "ur5" and ur5.end_effector == "tool0" and ur5.n == 6


def test_start_posture_of_the_wrong_size(scenario_file) -> None:
    with pytest.raises(
        pinforce.ScenarioError, match="start_posture has 2 entries; the robot has 3 joint coordinates"
    ):
        pinforce.build(pinforce.load_scenario(scenario_file({"robot": {"start_posture": [0.1, 0.2]}})))


def test_a_gain_of_the_wrong_shape_is_refused_when_built() -> None:
    with pytest.raises(pinforce.InvalidGain, match="gain Kp has shape \\(3,\\); expected 2 diagonal entries"):
        _build(**{"controller.Kp": [300.0, 500.0, 600.0]})


def test_an_unreachable_trajectory_is_refused_when_built() -> None:
    with pytest.raises(pinforce.UnreachableTarget):
        _build(**{"trajectory.radius": 2.0})


UR5_POSE = SCENARIOS / "ur5_table_pose.toml"


@pytest.mark.parametrize(
    ("path", "overrides", "words"),
    [
        (UR5, {"controller.Kp_rot": 50.0}, "gain Kp_rot is for the rotation rows of a pose task"),
        (UR5_POSE, {"controller.Kv_rot": []}, "give Kv_rot for the 3 rotation rows too, or 6 entries in Kv"),
        (UR5_POSE, {"controller.Kp": [2000.0] * 6}, "gain Kp has all 6 task rows already; remove Kp_rot"),
        (UR5_POSE, {"trajectory.orientation.tilt_axis": [0.0, 0.0, 1.0]}, "the tilt axis must be horizontal"),
        (UR5_POSE, {"controller.Kp_rot": -5.0}, "Kp_rot"),
    ],
)
def test_a_pose_task_with_wrong_gains_or_axes_is_refused_in_one_line(path, overrides, words) -> None:
    with pytest.raises(pinforce.PinforceError) as info:
        pinforce.build(pinforce.load_scenario(path, overrides=overrides))
    message = str(info.value)
    print(message)
    assert words in message and "\n" not in message


def test_a_pose_tasks_robot_and_reference_carry_the_orientation() -> None:
    setup = pinforce.build(pinforce.load_scenario(UR5_POSE, overrides={"simulation.duration": 0.1}))
    assert (setup.robot.p, setup.robot.r, setup.robot.task_dim) == (3, 3, 6)
    ref = setup.loop.trajectory.sample(0.0)
    assert ref.R_d is not None
    np.testing.assert_allclose(setup.robot.orientation(setup.q0), ref.R_d, atol=1e-8)  # the start holds R_d
    np.testing.assert_allclose(setup.robot.position(setup.q0), ref.Xd, atol=1e-8)


SHORT_LAW = """
from pinforce.control.robust import RobustTrackingController


class Short(RobustTrackingController):
    def compute(self, state, ref):
        out = super().compute(state, ref)
        return out._replace(U=out.U[:-1])
"""


def test_a_plug_in_law_whose_command_has_the_wrong_shape_is_bad_input_at_build(tmp_path) -> None:
    import shutil

    scenario = tmp_path / "paper.toml"
    shutil.copy(PAPER, scenario)
    (tmp_path / "short.py").write_text(SHORT_LAW)
    scenario.write_text(scenario.read_text().replace('"../../robots/planar3/planar3.urdf"', f'"{PLANAR3}"'))
    loaded = pinforce.load_scenario(scenario, overrides={"controller.type": "short:Short"})
    with pytest.raises(pinforce.ScenarioError, match=r"returns a command of shape \(2,\); it must be \(3,\)"):
        pinforce.build(loaded)


MJCF_SCENARIO = ROOT / "examples" / "mjcf" / "planar3_mjcf.toml"


def test_an_mjcf_robot_runs_as_the_same_arm_from_its_urdf() -> None:
    """[robot] mjcf: planar3's MuJoCo scene drives the same run as planar3.urdf, sample for sample
    (the two files give Pinocchio the same numbers), and the run records the scene as its file."""
    short = {"simulation.duration": 0.3}
    scene = _build(MJCF_SCENARIO, **short)
    urdf = _build(MJCF_SCENARIO, **short, **{"robot.mjcf": "", "robot.urdf": str(PLANAR3)})
    assert scene.robot.source is not None and scene.robot.source.mjcf.endswith("planar3_scene.xml")
    a, b = pinforce.run_simulation(scene), pinforce.run_simulation(urdf)
    assert a.status == b.status == "completed"
    for name in ("q", "v", "X", "U", "F"):
        np.testing.assert_array_equal(a.arrays()[name], b.arrays()[name], err_msg=name)
    assert np.abs(a.arrays()["F"]).max() > 1.0  # the stroke presses on the table


@pytest.mark.parametrize(
    ("overrides", "words"),
    [
        ({"robot.urdf": str(PLANAR3)}, "[robot] has both 'urdf' and 'mjcf'; keep one"),
        ({"robot.end_effector": ""}, "a robot given by mjcf needs its frame"),
        ({"robot.mjcf": "absent.xml"}, "MJCF file not found"),
    ],
)
def test_an_mjcf_robot_given_wrongly_is_one_line(overrides, words) -> None:
    with pytest.raises(pinforce.PinforceError) as info:
        _build(MJCF_SCENARIO, **overrides)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_a_scene_mujoco_cannot_build_exits_2_in_one_line_writing_nothing(tmp_path, capfd) -> None:
    """A mesh MuJoCo cannot read: `pinforce run` exits 2 with one line, MuJoCo's own output kept off
    the terminal (file descriptor 2 holds that line only), and no run folder is begun."""
    from pinforce.cli.main import main

    scene = (ROOT / "examples" / "mjcf" / "planar3_scene.xml").read_text()
    broken = '<asset><mesh name="gone" file="gone.stl"/></asset><worldbody><geom type="mesh" mesh="gone"/>'
    (tmp_path / "planar3_scene.xml").write_text(scene.replace("<worldbody>", broken, 1))
    (tmp_path / "scene.toml").write_text(MJCF_SCENARIO.read_text())
    status = main(["run", str(tmp_path / "scene.toml"), "--no-viewer", "--out", str(tmp_path / "run")])
    err = capfd.readouterr().err
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert "MuJoCo cannot read MJCF" in lines[0] and "gone.stl" in lines[0]
    assert not (tmp_path / "run").exists()


def test_the_mjcf_example_s_plane_is_its_scene_s_table() -> None:
    """pinforce's own plant takes its wall from [environment]: in the shipped example it is the top
    of the scene's table (the geometry the MuJoCo plant touches), and the stroke lies on it."""
    from pinforce.robot.mjcf import mujoco_model

    setup = _build(MJCF_SCENARIO)
    scene = mujoco_model(ROOT / "examples" / "mjcf" / "planar3_scene.xml")
    table = scene.geom("table")
    top = float(table.pos[2] + table.size[2])  # a box's half-size along z over its centre [m]
    env = setup.scenario.environment
    assert env.name == "plane" and env.params["normal"] == [0.0, 1.0]
    assert env.params["point"][1] == pytest.approx(top, abs=1e-12)
    x_range = (table.pos[0] - table.size[0], table.pos[0] + table.size[0])
    for point in (setup.scenario.trajectory.params["start"], setup.scenario.trajectory.params["end"]):
        assert x_range[0] < point[0] < x_range[1] and point[1] == pytest.approx(top, abs=1e-12)
