"""The MuJoCo plant against pinforce's own on the same spring, and what it refuses."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from helpers import PAPER, ROOT, assert_one_line_error
from pinforce.errors import PinforceError, URDFError
from pinforce.plants.drive import drive
from pinforce.plants.mujoco_plant import MuJoCoPlant
from pinforce.plants.mujoco_scene import MuJoCoModelError
from pinforce.robot.model import Robot
from pinforce.scenario.build import build
from pinforce.scenario.load import load_scenario
from pinforce.simulation.result import COMPLETED
from pinforce.simulation.simulate import simulate
from pinforce.world.environments.free_space import FreeSpace

UR5_MUJOCO = ROOT / "examples" / "scenarios" / "ur5_table_mujoco.toml"


def test_on_a_frictionless_plane_the_mujoco_plant_is_pinforce_s_spring() -> None:
    """Issue 23's test of done: a frictionless plane, a point contact, the same spring kₙ = 1500 N/m,
    b = 5 N·s/m: the normal force within 1 % and the path within 0.1 mm, sample by sample."""
    setup = build(load_scenario(UR5_MUJOCO, overrides={"simulation.duration": 1.5}))
    sim = setup.scenario.simulation
    assert setup.scenario.environment.params.friction == 0.0 and isinstance(setup.plant, MuJoCoPlant)
    ours = simulate(setup.loop, setup.q0, duration=sim.duration, dt=sim.dt, control_period=sim.dt)
    theirs = drive(setup.loop, setup.plant, setup.q0, duration=sim.duration, period=sim.dt)
    assert theirs.status == COMPLETED and len(theirs.t) == len(ours.t)
    n = setup.environment.unit_normal
    normal_ours, normal_theirs = -ours.F @ n, -theirs.F @ n  # the push into the table [N]
    assert normal_ours.min() > 5.0  # in contact throughout
    assert np.abs(normal_theirs - normal_ours).max() <= 0.01 * normal_ours.max()
    assert np.linalg.norm(theirs.X - ours.X, axis=1).max() <= 1e-4
    tangential = theirs.F - np.outer(theirs.F @ n, n)
    assert np.abs(tangential).max() <= 1e-9 * normal_theirs.max()  # frictionless: the force is normal


def test_the_plant_measures_the_force_the_tool_exerts_at_the_start() -> None:
    """The tool starts pressed δ = 6 mm into the table: the plate starts there, at kₙ δ (1500 N/m)."""
    setup = build(load_scenario(UR5_MUJOCO, overrides={"simulation.duration": 0.01}))
    assert isinstance(setup.plant, MuJoCoPlant)
    first = setup.plant.start(setup.q0, np.zeros(setup.robot.n))
    state = setup.robot.update(first.q, first.v)
    expected = setup.environment.compute_force(state.X, state.Xdot, setup.loop.trajectory.sample(0.0))
    assert first.F is not None
    np.testing.assert_allclose(first.F, expected, rtol=0.01, atol=1e-9 * np.abs(expected).max())
    np.testing.assert_array_equal(first.q, setup.q0)
    setup.plant.close()


def test_force_model_7_has_no_geometry_and_is_refused_in_one_line() -> None:
    overrides = {"plant.type": "mujoco", "environment.type": "paper-model", "simulation.duration": 0.01}
    with pytest.raises(MuJoCoModelError, match=r"no geometry for the MuJoCo plant: use a wall") as caught:
        build(load_scenario(PAPER, overrides=overrides))
    assert "\n" not in str(caught.value) and "mujoco_geometry(scene)" in str(caught.value)


def test_a_mesh_mujoco_cannot_read_is_one_line_and_mujoco_says_nothing(tmp_path, capfd) -> None:  # type: ignore[no-untyped-def]
    urdf = (ROOT / "robots" / "planar3" / "planar3.urdf").read_text()
    (tmp_path / "broken.stl").write_bytes(b"not a mesh at all")
    link = urdf.index("</link>")
    broken = '<collision><geometry><mesh filename="broken.stl"/></geometry></collision>'
    (tmp_path / "arm.urdf").write_text(urdf[:link] + broken + urdf[link:])
    robot = Robot.from_urdf(tmp_path / "arm.urdf", "tip", "xz")
    capfd.readouterr()
    with pytest.raises(
        URDFError, match=r"^the MuJoCo model of URDF .*arm\.urdf: MuJoCo cannot build it: "
    ) as caught:
        MuJoCoPlant(robot, FreeSpace(2), np.zeros(3), 1e-3)
    assert "\n" not in str(caught.value)
    out, err = capfd.readouterr()
    assert (out, err) == ("", "")


def test_an_unknown_integrator_is_refused() -> None:
    setup = build(load_scenario(PAPER, overrides={"simulation.duration": 0.01}))
    with pytest.raises(PinforceError, match="unknown MuJoCo integrator 'euler'"):
        MuJoCoPlant(setup.robot, setup.environment, setup.q0, 1e-3, integrator="euler")


def test_on_the_paper_s_circular_wall_the_mujoco_plant_keeps_the_contact_and_the_spring() -> None:
    """The paper's 0.76 m half circle pressed 5 cm into the circular wall (diag(120, 150) N/m): the
    contact never opens, the normal force stays within 0.3 N (of 4–7 N; measured 0.16 N) and the
    path within 0.5 mm (measured 0.25 mm) of pinforce's plant, sample by sample."""
    setup = build(load_scenario(PAPER, overrides={"plant.type": "mujoco"}))
    sim = setup.scenario.simulation
    ours = simulate(setup.loop, setup.q0, duration=sim.duration, dt=sim.dt, control_period=sim.dt)
    assert setup.plant is not None
    theirs = drive(setup.loop, setup.plant, setup.q0, duration=sim.duration, period=sim.dt)
    assert theirs.status == COMPLETED and len(theirs.t) == len(ours.t)
    force_ours, force_theirs = np.linalg.norm(ours.F, axis=1), np.linalg.norm(theirs.F, axis=1)
    assert force_theirs.min() > 0.5 * force_ours.min() > 0.0
    assert np.abs(force_theirs - force_ours).max() <= 0.3
    assert np.linalg.norm(theirs.X - ours.X, axis=1).max() <= 5e-4


def test_the_circular_wall_s_turning_plate_is_a_still_surface_for_friction() -> None:
    """μ = 0.3 on the paper's wall: while the tool slides at 1–4 m/s, the force it exerts on the
    wall has a tangential part along its sliding, never above μ times the normal part, and MuJoCo
    sees the contact slide at the tool's own speed: the plate that turns with the tool is still
    within each step (a mocap pivot), as the wall is."""
    overrides = {"plant.type": "mujoco", "environment.friction": 0.3, "simulation.duration": 0.6}
    setup = build(load_scenario(PAPER, overrides=overrides))
    sim = setup.scenario.simulation
    plant = setup.plant
    assert isinstance(plant, MuJoCoPlant)
    run = drive(setup.loop, plant, setup.q0, duration=sim.duration, period=sim.dt)
    assert run.status == COMPLETED
    n = np.array([setup.environment.normal(X) for X in run.X])
    normal = -np.einsum("ij,ij->i", run.F, n)  # the push out into the wall [N]
    tangential = run.F + normal[:, None] * n
    v = run.Xdot - np.einsum("ij,ij->i", run.Xdot, n)[:, None] * n  # the tool's sliding [m/s]
    touching = normal > 0.0
    sliding = touching & (np.linalg.norm(v, axis=1) > 0.1)  # (it sticks while it starts)
    along = np.einsum("ij,ij->i", tangential, v)[sliding]
    assert sliding.sum() > 100 and (along > 0.0).all()  # (the contact opens while it slides fast)
    assert (np.linalg.norm(tangential, axis=1) <= 0.3 * (1 + 1e-6) * normal + 1e-12).all()
    d = plant.data
    for _ in range(400):  # on from the last state, the command held, to a sample in contact
        measured = plant.step(run.U[-1], sim.dt)
        contacts = [c for c in d.contact[: d.ncon] if plant.tool in (c.geom1, c.geom2)]
        if contacts:
            break
    state = setup.robot.update(measured.q, measured.v)
    n_now = setup.environment.normal(state.X)
    speed = float(np.linalg.norm(state.Xdot - (state.Xdot @ n_now) * n_now))  # the tool's sliding
    slip = d.efc_vel[contacts[0].efc_address + 1 : contacts[0].efc_address + 3]  # against the plate
    assert speed > 1.0 and abs(float(np.linalg.norm(slip)) - speed) <= 0.02 * speed


def test_a_scenario_mujoco_cannot_build_is_exit_2_in_one_line_and_writes_nothing(tmp_path) -> None:  # type: ignore[no-untyped-def]
    urdf = (ROOT / "robots" / "planar3" / "planar3.urdf").read_text()
    (tmp_path / "broken.stl").write_bytes(b"not a mesh at all")
    link = urdf.index("</link>")
    broken = '<collision><geometry><mesh filename="broken.stl"/></geometry></collision>'
    (tmp_path / "arm.urdf").write_text(urdf[:link] + broken + urdf[link:])
    scenario = (ROOT / "examples" / "scenarios" / "paper_mujoco.toml").read_text()
    scenario = scenario.replace('urdf = "../../robots/planar3/planar3.urdf"', 'urdf = "arm.urdf"')
    (tmp_path / "bad.toml").write_text(scenario)
    proc = subprocess.run(
        [sys.executable, "-m", "pinforce", "run", "bad.toml", "--no-viewer", "--out", "out"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )
    assert_one_line_error(proc, "the MuJoCo model of URDF", "arm.urdf", "MuJoCo cannot build it", "STL")
    assert proc.stdout == "" and sorted(p.name for p in tmp_path.iterdir()) == [
        "arm.urdf",
        "bad.toml",
        "broken.stl",
    ]


def test_the_tool_sits_at_the_end_effector_frame_in_any_posture() -> None:
    import mujoco
    import pinocchio as pin

    setup = build(load_scenario(UR5_MUJOCO, overrides={"simulation.duration": 0.01}))
    plant = setup.plant
    assert isinstance(plant, MuJoCoPlant)
    robot, data = setup.robot, mujoco.MjData(plant.model)
    q = np.random.default_rng(7).uniform(-2.0, 2.0, robot.n)
    data.qpos[plant.qadr] = q
    mujoco.mj_kinematics(plant.model, data)
    pdata = robot.model.createData()
    pin.framesForwardKinematics(robot.model, pdata, q)
    ee = pdata.oMf[robot.frame_id]
    np.testing.assert_allclose(data.geom_xpos[plant.tool], ee.translation, rtol=0, atol=1e-12)
    np.testing.assert_allclose(data.geom_xmat[plant.tool].reshape(3, 3), ee.rotation, rtol=0, atol=1e-12)


def test_mujoco_s_direct_solref_stiffness_is_not_the_wall_s_spring() -> None:
    """contact = "solref": the table fixed, solref = (−1500, −5); the spring acts on the contact's
    acceleration, so the force is not kₙ·depth: over ur5_table's first second it is far from the
    plate model's (measured over the whole run: +166 %), which is kₙ·depth within 1 %."""
    forces = {}
    for contact in ("plate", "solref"):
        overrides = {"plant.contact": contact, "simulation.duration": 1.0}
        setup = build(load_scenario(UR5_MUJOCO, overrides=overrides))
        sim = setup.scenario.simulation
        assert setup.plant is not None
        run = drive(setup.loop, setup.plant, setup.q0, duration=sim.duration, period=sim.dt)
        assert run.status == COMPLETED
        forces[contact] = float(np.mean(-run.F @ setup.environment.unit_normal))
    assert forces["solref"] > 1.5 * forces["plate"] > 0.0
