"""The shipped arm scenarios end to end: tracking and force bounds, joint drift with and
without the null-space posture term, the command line on them, and bad inputs.

Measured with the shipped settings (RK4, dt = 1 ms), printed by the tests; the
bounds are a little looser.
"""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import pinforce
from helpers import ROOT, assert_one_line_error, dump_toml
from pinforce.scenario.load import parse_scenario
from pinforce.world.trajectories.oriented import Oriented, rotation

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SCENARIOS = ROOT / "examples" / "scenarios"

# name: error rms, max, final [m]; force rms and final ranges [N]; max |U| [N·m]; self-motion [rad];
# for a pose task the orientation error's rms and max [rad] too.
# Measured: ur5_table 3.01/7.25/2.25 mm, |F| rms 5.67 N, final 5.63 N, 32.7 N·m, 0.14 rad;
# panda_table 2.24/2.40/2.25 mm, 5.68 N, 5.63 N, 36.0 N·m, 0.19 rad;
# double_pendulum_segment 1.50/1.64/1.50 mm, 0.75 N, 0.75 N, 0.59 N·m, 0 rad (n = p);
# paper_nullspace 11.38/16.10/13.76 mm, 5.66 N, 4.55 N, 28.5 N·m, 0.31 rad;
# ur5_table_pose 2.42/4.78/2.25 mm, 5.78 N, 5.63 N, 32.6 N·m, 1.69 rad, orientation 0.39/1.01 mrad;
# ur5_table_tilted 2.45/5.04/2.25 mm, 5.77 N, 5.63 N, 32.3 N·m, 1.83 rad, 0.43/0.91 mrad;
# ur5_table_turning 2.46/5.02/2.25 mm, 5.76 N, 5.63 N, 32.6 N·m, 2.11 rad, 0.41/0.90 mrad;
# panda_table_pose 2.23/3.28/2.25 mm, 5.86 N, 5.63 N, 34.9 N·m, 1.84 rad, 1.36/4.12 mrad;
# kinova_table_pose 2.22/2.33/2.25 mm, 5.70 N, 5.62 N, 13.0 N·m, 2.14 rad, 1.54/2.56 mrad.
# The self-motion of a pose task is the wrist's turning that holds the tool: no null space is left
# on the 6-joint arms, one on the Panda, which its posture term holds.
BOUNDS: dict[str, dict[str, Any]] = {
    "ur5_table": dict(error=(0.0035, 0.008, 0.0026), force=((5.0, 6.3), (5.3, 5.9)), torque=36.0, self=0.2),
    # the same on the MuJoCo plant (docs/plants.md: within 0.2 % of it)
    "ur5_table_mujoco": dict(
        error=(0.0035, 0.008, 0.0026), force=((5.0, 6.3), (5.3, 5.9)), torque=36.0, self=0.2
    ),
    "panda_table": dict(
        error=(0.0026, 0.0028, 0.0026), force=((5.0, 6.3), (5.3, 5.9)), torque=40.0, self=0.25
    ),
    "double_pendulum_segment": dict(
        error=(0.0017, 0.0019, 0.0017), force=((0.6, 0.9), (0.6, 0.9)), torque=0.7, self=1e-6
    ),
    "paper_nullspace": dict(
        error=(0.013, 0.018, 0.0155), force=((5.0, 6.3), (4.0, 5.0)), torque=32.0, self=0.4
    ),
    "ur5_table_pose": dict(
        error=(0.0026, 0.0052, 0.0026),
        force=((5.5, 6.1), (5.5, 5.8)),
        torque=36.0,
        self=2.0,
        orientation=(0.0006, 0.0015),
    ),
    "ur5_table_tilted": dict(
        error=(0.0027, 0.0055, 0.0026),
        force=((5.5, 6.1), (5.5, 5.8)),
        torque=36.0,
        self=2.1,
        orientation=(0.0006, 0.0014),
    ),
    "ur5_table_turning": dict(
        error=(0.0027, 0.0055, 0.0026),
        force=((5.5, 6.1), (5.5, 5.8)),
        torque=36.0,
        self=2.4,
        orientation=(0.0006, 0.0014),
    ),
    "panda_table_pose": dict(
        error=(0.0024, 0.0036, 0.0026),
        force=((5.5, 6.2), (5.5, 5.8)),
        torque=40.0,
        self=2.1,
        orientation=(0.002, 0.0055),
    ),
    "kinova_table_pose": dict(
        error=(0.0024, 0.0025, 0.0026),
        force=((5.5, 5.9), (5.5, 5.8)),
        torque=16.0,
        self=2.7,
        orientation=(0.0018, 0.0045),
    ),
}
POSE = sorted(name for name, b in BOUNDS.items() if "orientation" in b)
# Scenarios on the URDF of an optional package, run where it is installed. Measured: fr3_table (franky-sim's
# FR3 and its hand) 2.43/3.22/2.25 mm, |F| rms 5.74 N, final 5.62 N, 38.3 N·m, 0.059 rad.
EXTRA_BOUNDS: dict[str, tuple[str, dict[str, Any]]] = {
    "fr3_table": (
        "franky_sim",
        dict(error=(0.0028, 0.0036, 0.0026), force=((5.3, 6.2), (5.3, 5.9)), torque=42.0, self=0.1),
    ),
}


def test_every_shipped_scenario_is_covered() -> None:
    shipped = {p.stem for p in SCENARIOS.glob("*.toml")}
    # paper.toml: tests/scenario/test_paper.py; paper_mujoco.toml: tests/plants/test_mujoco_plant.py
    assert shipped == set(BOUNDS) | set(EXTRA_BOUNDS) | {"paper", "paper_mujoco"}


@pytest.fixture(scope="module")
def runs() -> dict[str, tuple[pinforce.Setup, pinforce.Result]]:
    out = {}
    for name in BOUNDS:
        setup = pinforce.build(pinforce.load_scenario(SCENARIOS / f"{name}.toml"))
        out[name] = (setup, pinforce.run_simulation(setup))
    return out


def _line(name: str, s: dict[str, Any]) -> str:
    return (
        f"{name}: error rms {1e3 * s['rms_error_m']:.2f} mm, max {1e3 * s['max_error_m']:.2f} mm, "
        f"final {1e3 * s['final_error_m']:.2f} mm; |F| max {s['max_force_n']:.2f} N, "
        f"rms {s['rms_force_n']:.2f} N, "
        f"final {s['final_force_n']:.2f} N; max |U| {s['max_abs_torque_nm']:.1f} N·m; "
        f"max |q̇| {s['max_joint_speed_rad_s']:.2f} rad/s, self-motion {s['self_motion_rad']:.3f} rad, "
        f"posture change {s['final_posture_change_rad']:.4f} rad; {s['wall_time_s']:.1f} s wall"
    )


@pytest.mark.parametrize("name", sorted(BOUNDS))
def test_scenario_meets_its_bounds(runs, name: str) -> None:
    setup, res = runs[name]
    _check_bounds(name, setup, res, BOUNDS[name])


@pytest.mark.parametrize("name", sorted(EXTRA_BOUNDS))
def test_a_scenario_on_an_optional_package_meets_its_bounds(name: str) -> None:
    package, bounds = EXTRA_BOUNDS[name]
    pytest.importorskip(package)
    setup = pinforce.build(pinforce.load_scenario(SCENARIOS / f"{name}.toml"))
    _check_bounds(name, setup, pinforce.run_simulation(setup), bounds)


def _check_bounds(name: str, setup: pinforce.Setup, res: pinforce.Result, b: dict[str, Any]) -> None:
    s = res.summary()
    print(_line(name, s))
    assert res.status == "completed" and [c.key for c in setup.preconditions] == ["condition_10"]
    assert all(c.holds for c in setup.preconditions)
    assert s["rms_error_m"] < b["error"][0] and s["max_error_m"] < b["error"][1]
    assert s["final_error_m"] < b["error"][2]
    (rms_lo, rms_hi), (final_lo, final_hi) = b["force"]
    assert rms_lo < s["rms_force_n"] < rms_hi and final_lo < s["final_force_n"] < final_hi
    assert s["max_abs_torque_nm"] < b["torque"]
    assert s["self_motion_rad"] < b["self"]
    assert s["wall_time_s"] < 30.0
    if "orientation" in b:
        print(
            f"{name}: orientation error rms {1e3 * s['rms_orientation_error_rad']:.2f} mrad, "
            f"max {1e3 * s['max_orientation_error_rad']:.2f} mrad"
        )
        assert s["rms_orientation_error_rad"] < b["orientation"][0]
        assert s["max_orientation_error_rad"] < b["orientation"][1]
        assert s["final_orientation_error_rad"] < 1e-6
    else:
        assert "max_orientation_error_rad" not in s


@pytest.mark.parametrize("name", ["ur5_table", "panda_table", *POSE])
def test_the_tool_stays_on_the_table_and_draws_the_circle(runs, name: str) -> None:
    setup, res = runs[name]
    wall, pressed = setup.environment, setup.loop.trajectory
    if isinstance(pressed, Oriented):  # a pose task: the pressed position, with R_d beside it
        pressed = pressed.position
    assert isinstance(wall, pinforce.PlaneWall) and isinstance(pressed, pinforce.Shifted)
    circle = pressed.inner  # the circle on the table; the reference is pressed 6 mm into it
    assert isinstance(circle, pinforce.Circle3D)
    depth = wall.penetration(res.X)
    print(f"{name}: penetration {1e3 * depth.min():.2f} to {1e3 * depth.max():.2f} mm")
    assert depth.min() > 0.001 and depth.max() < 0.0065  # in contact all along, never deeper than Xd
    radius = np.linalg.norm(circle.in_plane(res.X), axis=1)
    assert np.abs(radius - circle.radius).max() < 0.006
    angle = np.unwrap(np.arctan2(*circle.in_plane(res.X).T[::-1]))
    assert angle[-1] - angle[0] == pytest.approx(2 * np.pi, abs=0.05)  # the whole circle
    np.testing.assert_allclose(res.F[:, :2], 0.0)  # a frictionless table pushes along z only


def _normal_force_spread(res: pinforce.Result) -> float:
    """The std of the table's normal force [N] over the drawing once the first contact has settled
    (0.5 s to the end of the circle, 4 s)."""
    drawing = (res.t >= 0.5) & (res.t <= 4.0)
    return float(np.std(res.F[drawing, 2]))


def _tool_rotations(setup: pinforce.Setup, res: pinforce.Result, stride: int = 50) -> np.ndarray:
    """The end effector's orientation R (k, 3, 3) along the run, by forward kinematics."""
    model, frame = setup.robot.model, setup.robot.model.getFrameId(setup.robot.end_effector)
    data = model.createData()
    out = []
    for q in res.q[::stride]:
        pin.framesForwardKinematics(model, data, q)
        out.append(data.oMf[frame].rotation.copy())
    return np.array(out)


# pose task: (its position-only run, margin on the max error [m], bound on the normal force's std [N]).
# Measured (same machine): ur5 pose 2.42/4.78 mm, std 0.94 N against ur5_table's 3.01/7.25 mm, 1.03 N;
# panda pose 2.23/3.28 mm, 0.54 N against panda_table's 2.24/2.40 mm, 0.12 N: held, the Panda's hand
# cannot lag, and with Kp_z fixed (the same press) no gain tried won back its max or its force's
# steadiness (Kp_xy 10000 N/m, Kv_z 2000 N·s/m: 3.08 mm, 0.50 N). Law (8) compensates G only: the
# Coriolis and centrifugal torques H at the circle's fastest point (t = 2.15 s) push the held hand
# 0.8 mm deeper; impedance control, which compensates H and feeds Ẍd forward, meets the bounds
# (test below). kinova_table_pose is compared with a position-only variant further down.
AGAINST_POSITION_ONLY = {
    "ur5_table_pose": ("ur5_table", 0.0, None),
    "panda_table_pose": ("panda_table", 0.0009, 0.6),
}


@pytest.mark.parametrize("name", sorted(AGAINST_POSITION_ONLY))
def test_a_perpendicular_pose_task_tracks_and_presses_as_well_as_the_position_task(runs, name: str) -> None:
    """The tool held perpendicular to the table (the position-only run lets it turn by 0.43 and
    0.56 rad), the position tracked at least as well (rms; max within the stated margin), the
    same press, a normal force at least as steady (within the stated bound)."""
    other, margin, spread_bound = AGAINST_POSITION_ONLY[name]
    (_, pose), (_, position) = runs[name], runs[other]
    s, o = pose.summary(), position.summary()
    spread, spread_o = _normal_force_spread(pose), _normal_force_spread(position)
    print(
        f"{name}: tool rotation {s['tool_rotation_max_rad']:.4f} rad "
        f"against {o['tool_rotation_max_rad']:.4f}; "
        f"std of f_n {spread:.3f} N against {spread_o:.3f} N"
    )
    print(_line(name, s))
    print(_line(other, o))
    assert s["tool_rotation_max_rad"] < 0.005 and o["tool_rotation_max_rad"] > 0.4
    assert s["rms_error_m"] <= o["rms_error_m"] and s["max_error_m"] <= o["max_error_m"] + margin
    assert s["final_force_n"] == pytest.approx(o["final_force_n"], abs=0.01)  # Kp_z unchanged: the same press
    assert s["rms_force_n"] == pytest.approx(o["rms_force_n"], rel=0.04)
    assert spread <= (spread_o if spread_bound is None else spread_bound)
    if name == "panda_table_pose":  # n = 7 > 6: the posture term holds the elbow's swing
        assert s["nullspace_posture_term"] is True and s["final_posture_change_rad"] < 0.02


def test_the_pandas_pose_task_under_impedance_control_tracks_and_presses_as_well_as_panda_table(runs) -> None:
    """panda_table_pose with impedance control (H compensated, Ẍd fed forward, the 6-D
    operational-space inertia): what law (8) misses at the fastest point is H. Measured:
    2.23/2.25 mm against panda_table's 2.24/2.40 mm, f_n std below 0.01 N against 0.12 N, the
    hand within 1e-4 rad."""
    overrides = {
        "controller.type": "impedance",
        "controller.inertia": 2.0,
        "controller.inertia_rot": 0.05,
        "controller.Kv": [600.0, 600.0, 300.0],
    }
    setup = pinforce.build(pinforce.load_scenario(SCENARIOS / "panda_table_pose.toml", overrides=overrides))
    pose = pinforce.run_simulation(setup)
    position = runs["panda_table"][1]
    s, o = pose.summary(), position.summary()
    spread, spread_o = _normal_force_spread(pose), _normal_force_spread(position)
    print(_line("panda_table_pose, impedance", s) + f"; std of f_n {spread:.4f} N")
    print(_line("panda_table", o) + f"; std of f_n {spread_o:.4f} N")
    assert s["max_orientation_error_rad"] < 1e-3
    assert s["rms_error_m"] <= o["rms_error_m"] and s["max_error_m"] <= o["max_error_m"]
    assert s["final_force_n"] == pytest.approx(o["final_force_n"], abs=0.02)
    assert spread <= spread_o


def test_the_kinova_holding_its_hand_tracks_as_well_as_without() -> None:
    """kinova_table_pose against its position-only variant with the table scenarios' gains
    (Kp = diag(2000, 2000, 2500) N/m, Kv = 200 N·s/m, the posture term on), started hand down
    from the pose run's start; at 0.25 ms, within the position task's step limit (0.54 ms).
    Measured with the hand down (tool_axis = "x"): 2.22/2.33 mm against 2.23/2.26 mm (the pose
    run's max, 0.07 mm more, is its first contact), f_n std 0.054 against 0.026 N (both
    within 1 % of the 5.63 N press), the hand within 2.6 mrad against 300 mrad of turning,
    and its fingers 15 mm or more above the table."""
    path = SCENARIOS / "kinova_table_pose.toml"
    setup = pinforce.build(pinforce.load_scenario(path))
    pose = pinforce.run_simulation(setup)
    table = tomllib.loads(path.read_text())
    del table["trajectory"]["orientation"], table["controller"]["Kp_rot"], table["controller"]["Kv_rot"]
    table["robot"]["rotation_axes"] = ""
    table["robot"]["start_posture"] = setup.q0.tolist()
    table["controller"].update(Kp=[2000.0, 2000.0, 2500.0], Kv=[200.0, 200.0, 200.0])
    table["controller"]["nullspace"] = {"enabled": True, "Kp": 20.0, "Kv": 4.0}
    table["simulation"]["dt"] = 2.5e-4
    position = pinforce.run_simulation(pinforce.build(parse_scenario(table, path)))
    s, o = pose.summary(), position.summary()
    spread, spread_o = _normal_force_spread(pose), _normal_force_spread(position)
    print(_line("kinova_table_pose", s) + f"; std of f_n {spread:.4f} N")
    print(_line("kinova, position only", o) + f"; std of f_n {spread_o:.4f} N")
    assert position.status == "completed" and o["tool_rotation_max_rad"] > 0.25
    assert s["max_orientation_error_rad"] < 0.0045
    assert s["rms_error_m"] <= o["rms_error_m"] and s["max_error_m"] <= o["max_error_m"] + 1e-4
    assert s["final_force_n"] == pytest.approx(o["final_force_n"], abs=0.01)
    assert spread < 0.1 and spread_o < 0.1
    lowest = _lowest_finger(setup.robot, pose)
    print(f"the hand's lowest finger frame is {1e3 * (lowest - 0.15):.1f} mm above the table")
    assert lowest > 0.15 + 0.01  # the hand points down at the table: no finger goes into it


def _lowest_finger(robot: pinforce.Robot, result: pinforce.Result) -> float:
    """The lowest height [m] of the finger frames over the run."""
    model = robot.model
    data = model.createData()
    fingers = [i for i, frame in enumerate(model.frames) if "finger" in frame.name]
    lowest = np.inf
    for q in result.q[::20]:
        pin.framesForwardKinematics(model, data, q)
        lowest = min(lowest, min(float(data.oMf[i].translation[2]) for i in fingers))
    return lowest


# name: the tool's tilt from world -z at the start and at the end [deg]; the end's (tilt, axis, yaw)
TURNS = {
    "ur5_table_pose": (0.0, 0.0, (0.0, (1.0, 0.0, 0.0), -90.0)),
    "ur5_table_tilted": (20.0, 20.0, (20.0, (1.0, 0.0, 0.0), -90.0)),
    "ur5_table_turning": (0.0, 20.0, (20.0, (1.0, 0.0, 0.0), 0.0)),
}


@pytest.mark.parametrize("name", sorted(TURNS))
def test_the_tool_follows_its_orientation(runs, name: str) -> None:
    """Measured by forward kinematics: tilted, 19.97 to 20.04 deg all along; turning, from 0 to
    20.000 deg and a quarter turn of yaw; the angle of R_d Rᵀ below 1.0 mrad; the final R the end
    orientation to 1e-7 rad."""
    setup, res = runs[name]
    start, end, (tilt, axis, yaw) = TURNS[name]
    R = _tool_rotations(setup, res)
    tilt_deg = np.degrees(np.arccos(np.clip(-R[:, 2, 2], -1.0, 1.0)))  # tool z against world -z
    final = pin.log3(rotation(tilt, axis, yaw) @ R[-1].T)
    print(
        f"{name}: tilt {tilt_deg[0]:.3f} to {tilt_deg[-1]:.3f} deg (min {tilt_deg.min():.3f}, max "
        f"{tilt_deg.max():.3f}); angle of R_d Rᵀ max {res.orientation_angle.max():.2e} rad; final "
        f"against the end orientation {np.linalg.norm(final):.1e} rad"
    )
    assert tilt_deg[0] == pytest.approx(start, abs=1e-3) and tilt_deg[-1] == pytest.approx(end, abs=1e-3)
    if start == end:
        assert np.abs(tilt_deg - start).max() < 0.1
    else:  # the turn goes one way, along the circle's time law
        assert np.all(np.diff(tilt_deg) > -0.05)
    assert res.orientation_angle.max() < 0.0012
    assert np.linalg.norm(final) < 1e-6


@pytest.mark.parametrize("name", ["ur5_table", "panda_table", "paper_nullspace"])
def test_the_posture_term_stops_the_drift(runs, name: str) -> None:
    """Measured without the term: ur5 self-motion 5.98 rad, posture change after the closed
    circle 4.65 rad; panda 3.56 and 2.48 rad; paper 10.26 rad, max |q̇| 19.3 rad/s."""
    _setup, with_term = runs[name]
    scenario = pinforce.load_scenario(
        SCENARIOS / f"{name}.toml", overrides={"controller.nullspace.enabled": False}
    )
    without = pinforce.run_simulation(pinforce.build(scenario))
    on, off = with_term.summary(), without.summary()
    print(_line(name + " with the term", on))
    print(_line(name + " without it", off))
    assert off["nullspace_posture_term"] is False and on["nullspace_posture_term"] is True
    assert off["self_motion_rad"] > 10 * on["self_motion_rad"]
    assert off["self_motion_rad"] > 2.0
    if name != "paper_nullspace":  # a full circle: the task returns to its start, so should the joints
        assert on["final_posture_change_rad"] < 0.02 < 1.0 < off["final_posture_change_rad"]


def test_force_position_holds_its_setpoint_on_the_table_whatever_its_stiffness() -> None:
    """Measured (UR5, ΔKe_z 0 and 1400 N/m): law (8) ends at 4.29 and 7.35 N; force/position at
    5.000 N both times, tracking rms 2.13 and 4.35 mm."""
    final: dict[tuple[str, float], float] = {}
    for kind in ("robust", "force-position"):
        for dKe in (0.0, 1400.0):
            overrides = {"controller.type": kind, "environment.delta_Ke": [200.0, 200.0, dKe]}
            scenario = pinforce.load_scenario(SCENARIOS / "ur5_table.toml", overrides=overrides)
            res = pinforce.run_simulation(pinforce.build(scenario))
            s = res.summary()
            print(f"{kind}, dKe_z = {dKe:g} N/m: " + _line("ur5_table", s))
            assert res.status == "completed" and s["rms_error_m"] < 0.005
            np.testing.assert_allclose(res.F[:, :2], 0.0)
            final[kind, dKe] = s["final_force_n"]
    assert final["force-position", 0.0] == pytest.approx(5.0, abs=0.01)
    assert final["force-position", 1400.0] == pytest.approx(5.0, abs=0.01)
    assert final["robust", 1400.0] - final["robust", 0.0] > 2.0  # law (8) presses harder on a stiffer table


def test_a_rough_table_drags_on_the_tool(runs) -> None:
    """Measured (UR5, μ = 0.3): |F_t| / f_n = 0.300 in contact, error rms 3.09 mm against 3.01 without."""
    scenario = pinforce.load_scenario(SCENARIOS / "ur5_table.toml", overrides={"environment.friction": 0.3})
    rough = pinforce.run_simulation(pinforce.build(scenario))
    smooth = runs["ur5_table"][1]
    normal = rough.F[:, 2]  # the table's normal is z
    contact = np.abs(normal) > 1.0
    ratio = np.linalg.norm(rough.F[contact, :2], axis=1) / np.abs(normal[contact])
    print(_line("ur5_table, mu = 0.3", rough.summary()) + f"; |F_t|/f_n median {np.median(ratio):.4f}")
    assert rough.status == "completed" and contact.mean() > 0.95
    assert np.median(ratio) == pytest.approx(0.3, abs=0.003) and ratio.max() <= 0.3 + 1e-9
    assert smooth.summary()["rms_error_m"] < rough.summary()["rms_error_m"] < 0.004


# ---- the command line on arm scenarios -------------------------------------------------


def _run(*args: str | Path, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=ROOT, env=env
    )


def _summary(out: Path) -> dict[str, Any]:
    assert {"summary.json", "trajectory.npz", "fig1_path.png", "fig2_control.png"} <= {
        p.name for p in out.iterdir()
    }
    assert (out / "fig1_path.png").stat().st_size > 20_000
    return json.loads((out / "summary.json").read_text())


def test_pinforce_run_on_the_ur5_records_where_the_meshes_are(tmp_path: Path) -> None:
    out = tmp_path / "ur5"
    proc = _run("-m", "pinforce", "run", SCENARIOS / "ur5_table.toml", "--no-viewer", "--out", out)
    assert proc.returncode == 0, proc.stderr
    s = _summary(out)
    assert s["robot"] == "ur5" and s["robot_example_robot_data"] == "ur5" and s["dof"] == 6
    assert Path(s["robot_urdf"]).is_file() and s["robot_missing_meshes"] == []
    assert all(Path(d).is_dir() for d in s["robot_package_dirs"])
    assert s["condition_10"]["holds"] and s["environment"] == "plane"
    with np.load(out / "trajectory.npz") as npz:
        assert npz["X"].shape == (5001, 3) and npz["q"].shape == (5001, 6)


def test_the_example_script_runs_the_panda(tmp_path: Path) -> None:
    out = tmp_path / "panda"
    proc = _run(
        "examples/circle_track.py", "--scenario", SCENARIOS / "panda_table.toml", "--no-viewer", "--out", out
    )
    assert proc.returncode == 0, proc.stderr
    s = _summary(out)
    assert s["robot"] == "panda" and s["dof"] == 7
    assert s["robot_locked_joints"] == {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def test_pinforce_robots_lists_dof_and_frames() -> None:
    proc = _run("-m", "pinforce", "robots")
    assert proc.returncode == 0, proc.stderr
    lines = {line.split()[0]: line.split() for line in proc.stdout.splitlines()[1:] if line.strip()}
    assert lines["ur5"][1:3] == ["6", "tool0"]
    assert lines["panda"][1:3] == ["7", "panda_hand_tcp"]
    assert lines["double_pendulum"][1:3] == ["2", "tip"]


def _ur5_variant(tmp_path: Path, changes: dict[str, Any]) -> Path:
    table = tomllib.loads((SCENARIOS / "ur5_table.toml").read_text())
    table = copy.deepcopy(table)
    for section, values in changes.items():
        for key, value in values.items():
            if isinstance(value, dict):
                table[section].setdefault(key, {}).update(value)
            else:
                table[section][key] = value
    path = tmp_path / "variant.toml"
    path.write_text(dump_toml(table) + "\n")
    return path


BAD_ARM_INPUTS = {
    "unknown robot name": (
        {"robot": {"name": "ur6"}},
        ["unknown robot 'ur6'", "ur5", "panda", "double_pendulum"],
    ),
    "unknown frame": ({"robot": {"end_effector": "gripper"}}, ["frame 'gripper' not found", "tool0"]),
    "unreachable point": (
        {"trajectory": {"center": [0.3, 0.11, 0.15], "radius": 0.7, "start_angle_deg": 180.0}},
        ["first unreachable point is Xd = [0.9511, -0.1472, 0.144] m at t = 1.840 s", "ur5"],
    ),
    "gain of the wrong size": (
        {"controller": {"Kp": [2000.0, 2000.0]}},
        ["gain Kp has shape (2,)", "expected 3"],
    ),
    "null-space gain of the wrong size": (
        {"controller": {"nullspace": {"Kv": [1.0, 2.0, 3.0]}}},
        ["gain nullspace.Kv has shape (3,)", "expected 6"],
    ),
    "IK does not converge": (
        {"robot": {"start_posture": [0.0] * 6, "ik_max_iterations": 4}},
        ["did not converge", "in 4 iterations", "ik_max_iterations"],
    ),
    "URDF not in example-robot-data": (
        {"robot": {"name": "", "urdf": "example-robot-data:ur_description/urdf/ur6_robot.urdf"}},
        ["'example-robot-data:ur_description/urdf/ur6_robot.urdf' is not a file of the installed"],
    ),
    "circle in a 2-D task space": (
        {
            "robot": {"task_axes": "xz"},
            "controller": {"Kp": 2000.0, "Kv": 200.0, "Lambda": 10.0, "C": 1.0},
            "environment": {"type": "none"},
        },
        ["circle3d trajectory needs a 3-axis task space"],
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_ARM_INPUTS))
def test_bad_arm_input_gets_one_line_and_status_2(tmp_path: Path, case: str) -> None:
    changes, fragments = BAD_ARM_INPUTS[case]
    proc = _run(
        "-m", "pinforce", "run", _ur5_variant(tmp_path, changes), "--no-viewer", "--out", tmp_path / "o"
    )
    assert_one_line_error(proc, *fragments)
    out = tmp_path / "o"
    assert not out.exists(), f"a refused run left its --out folder behind, holding {sorted(os.listdir(out))}"


SCENE_PROBE = """
import json, sys
import pinforce
from pinforce.viewing.recording import build_scene
scene = build_scene(pinforce.Result.load(__import__("pathlib").Path(sys.argv[1])))
paths = sorted({c.path.lower() for c in scene.commands if hasattr(c, "path")})
print(json.dumps({"paths": paths, "frames": len(scene.frames), "tips": scene.tips[[0, -1]].tolist()}))
"""


@pytest.mark.parametrize("name", ["ur5_table", "panda_table", "double_pendulum_segment", "kinova_table_pose"])
def test_the_run_folder_lets_the_viewer_show_the_arm_and_its_wall(runs, tmp_path: Path, name: str) -> None:
    """From summary.json alone: the same model (locked joints, added frames), its meshes, the plane wall;
    the Kinova's meshes found from a URDF named inside example-robot-data.

    The scene is built in a child process: meshcat stays out of the test process.
    """
    setup, result = runs[name]
    out = pinforce.write_outputs(result, setup, tmp_path / name)
    proc = _run("-c", SCENE_PROBE, out)
    assert proc.returncode == 0, proc.stderr
    scene = json.loads(proc.stdout.strip().splitlines()[-1])
    arm = [p for p in scene["paths"] if p.startswith("/meshcat/arm/")]
    print(f"{name}: {len(arm)} visuals, {scene['frames']} frames")
    assert len(arm) >= 3 and "/meshcat/wall" in scene["paths"]
    tips = np.array(scene["tips"])[:, list(setup.robot.axes)]  # the scene's tip is the run's end effector
    np.testing.assert_allclose(tips, result.X[[0, -1]], atol=1e-9)
