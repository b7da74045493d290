"""A run from a built scenario: simulate, then write the contract files."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pinforce.assembly import Setup
from pinforce.drift import joint_drift
from pinforce.environments import CircularWall, PlaneWall
from pinforce.limits import limit_excess
from pinforce.plots import plot_error_force, plot_path, plot_path_in_plane, plot_torques
from pinforce.result import Result
from pinforce.simulation import simulate, simulate_adaptive
from pinforce.trajectory_3d import Circle3D

FIGURES = ("fig1_path.png", "fig2_control.png", "fig3_error_force.png")


def describe(setup: Setup) -> dict[str, Any]:
    """What the summary says of the set-up: scenario, robot, environment, condition (10), start.

    It also keeps what the viewer needs to rebuild the scene from the run folder
    alone: the absolute ``urdf`` path, ``end_effector``, ``task_axes`` (task
    coordinate i is world axis ``task_axes[i]``), ``wall`` (centre [m] and
    radius [m] in task coordinates, or None if the environment is not a wall),
    ``plane`` (point [m] and unit normal of a plane wall, task coordinates, or None)
    and the ``robot_*`` keys of :meth:`RobotSource.describe` (package dirs, locked
    joints, added frames).
    """
    s, robot, env, cond = setup.scenario, setup.robot, setup.environment, setup.condition
    wall = {"center": env.center.tolist(), "radius": env.radius} if isinstance(env, CircularWall) else None
    plane = (
        {"point": env.point.tolist(), "normal": env.normal.tolist()} if isinstance(env, PlaneWall) else None
    )
    return {
        "scenario": s.name,
        "scenario_file": s.path.name,
        "overrides": s.overrides,
        "controller": s.controller.type,
        "robot": robot.name,
        "urdf": robot.source.urdf if robot.source is not None else str(s.resolve(s.robot.urdf).resolve()),
        "end_effector": robot.end_effector,
        "task_axes": robot.task_axes,
        "environment": s.environment.type,
        "wall": wall,
        "plane": plane,
        "Ke": env.Ke.tolist(),
        "delta_Ke": env.delta_Ke.tolist(),
        "K1": setup.lyapunov.K1.tolist(),
        "condition_10": {
            "holds": cond.holds,
            "margin": cond.margin,
            "eigenvalues": cond.eigenvalues.tolist(),
        },
        "q0_rad": setup.q0.tolist(),
        "effort_limit_nm": robot.effort_limit.tolist(),
        "dof": robot.n,
        "trajectory": s.trajectory.type,
        "nullspace_posture_term": s.controller.nullspace.enabled,
        **(robot.source.describe() if robot.source is not None else {}),
    }


def run_simulation(setup: Setup, reference: bool = False) -> Result:
    """Simulate the scenario (fixed step, or the adaptive reference if asked); never raises on divergence."""
    sim = setup.scenario.simulation
    common: dict[str, Any] = dict(
        duration=sim.duration, dt=sim.dt, max_joint_speed=sim.max_joint_speed, lyapunov=setup.lyapunov
    )
    if reference:
        result = simulate_adaptive(setup.loop, setup.q0, **common)
    else:
        result = simulate(
            setup.loop,
            setup.q0,
            integrator=sim.integrator,
            control_period=sim.control_period or None,
            **common,
        )
    result.metadata = describe(setup)
    result.metadata.update(joint_drift(setup.robot, result))
    result.metadata.update(limit_excess(setup.robot, result))
    return result


def write_outputs(result: Result, setup: Setup, out_dir: str | Path) -> Path:
    """Write summary.json, trajectory.npz and the figures into out_dir; returns it."""
    out = Path(out_dir)
    result.save(out)
    if len(result.t) >= 2:
        model = setup.robot.model
        joint_names = [model.names[i] for i in range(1, model.njoints)]
        if setup.robot.p == 3:
            trajectory = setup.loop.trajectory
            circle = trajectory if isinstance(trajectory, Circle3D) else None
            plot_path_in_plane(result, circle, setup.environment, out / FIGURES[0])
        else:
            plot_path(result, setup.robot.task_axes, setup.environment, out / FIGURES[0])
        plot_torques(result, joint_names, out / FIGURES[1])
        plot_error_force(result, out / FIGURES[2])
    return out


def format_summary(result: Result) -> str:
    """A few lines for the terminal."""
    s = result.summary()
    limit = s.get("joint_limit_exceeded")
    warning = (
        f"\n  warning: joint '{limit['joint']}' left its position limits at t = {limit['t_s']:.3f} s "
        f"(by up to {limit['excess_rad']:.3g} rad); the simulation does not enforce them"
        if limit
        else ""
    )
    return (
        f"{s['scenario']} on {s['robot']} against {s['environment']}: {s['status']} "
        f"({s['steps']} steps of {s['dt_s']:g} s, {s['wall_time_s']:.2f} s wall, "
        f"{s['real_time_factor']:.1f}x real time)\n"
        f"  error rms {1e3 * s['rms_error_m']:.2f} mm, max {1e3 * s['max_error_m']:.2f} mm, "
        f"final {1e3 * s['final_error_m']:.2f} mm; max |U| {s['max_abs_torque_nm']:.2f} N·m; "
        f"max |F| {s['max_force_n']:.2f} N, rms {s['rms_force_n']:.2f} N" + warning
    )
