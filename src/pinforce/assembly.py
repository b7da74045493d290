"""From a validated scenario to the objects of a run: robot, trajectory, environment, controller.

:func:`build` checks condition (10) and solves the start posture; :func:`build_controller`
turns the [controller] and [uncertainty] tables into a controller with its decorators.

Controller types (``controller.type``), all on the same Kp, Kv of the table:

- ``robust``: law (8)-(9) (Kp, Kv, Lambda, K, C);
- ``pd``: law (8) with K = 0, the classical Jᵀ PD plus gravity (stiffness control);
- ``impedance``: impedance control with inertia shaping, target stiffness Kp,
  damping Kv, inertia ``[controller.impedance] inertia``;
- ``sliding-mode``: PD plus η sat(s/φ) on s = ė + Λ e (``[controller.sliding_mode]``);
- ``force-position``: tangential PD (Kp, Kv) and a normal force setpoint
  (``[controller.force_position]``), along the plane wall's normal, or else
  radially about the trajectory's centre (the circular wall).

The uncertainty decorators (:mod:`pinforce.uncertainty`) wrap it, innermost first:
model error, measurement noise, delay, saturation.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pinforce.controllers import (
    Controller,
    ForcePositionController,
    ForcePositionGains,
    ImpedanceController,
    ImpedanceGains,
    NullSpacePosture,
    RobustTrackingController,
    SlidingModeController,
    SlidingModeGains,
)
from pinforce.environments import CircularWall, Environment, FreeSpace, PaperForceModel, PlaneWall
from pinforce.errors import PinforceError, ScenarioError, UnstableGains
from pinforce.gains import Condition10, RobustGains, condition_10
from pinforce.ik import check_reachable, solve_position_ik
from pinforce.lyapunov import Lyapunov
from pinforce.robot import Robot
from pinforce.simulation import ClosedLoop
from pinforce.trajectory import Trajectory
from pinforce.uncertainty import Delayed, ModelGravity, NoisyMeasurement, Saturated, scaled_model

if TYPE_CHECKING:
    from pinforce.scenario import EnvironmentSpec, Scenario, TrajectorySpec

CONTROLLERS = ("robust", "pd", "impedance", "sliding-mode", "force-position")


@dataclass
class Setup:
    """Everything a run needs, built from a scenario."""

    scenario: Scenario
    robot: Robot
    loop: ClosedLoop
    q0: np.ndarray
    condition: Condition10
    lyapunov: Lyapunov

    @property
    def environment(self) -> Environment:
        return self.loop.environment


def load_robot(scenario: Scenario) -> Robot:
    """The scenario's robot: a URDF file (meshes found through package dirs) or a catalogue arm by name."""
    from pinforce.catalog import load_arm

    rs = scenario.robot
    if rs.name:
        return load_arm(rs.name, rs.end_effector, rs.task_axes)
    package_dirs = [str(scenario.resolve(d)) for d in rs.package_dirs]
    return Robot.from_urdf(scenario.resolve(rs.urdf), rs.end_effector, rs.task_axes or "xyz", package_dirs)


def _trajectory(ts: TrajectorySpec, p: int, task_axes: str, offset: np.ndarray) -> Trajectory:
    """The scenario's trajectory, shifted by ``offset`` (p,) [m] (into a plane wall)."""
    from pinforce.trajectory import CircleArc
    from pinforce.trajectory_3d import Circle3D, Segment

    start, sweep = math.radians(ts.start_angle_deg), math.radians(ts.sweep_deg)
    if ts.type == "segment":
        for key in ("start", "end"):
            if len(getattr(ts, key)) != p:
                raise ScenarioError(
                    f"trajectory.{key} has {len(getattr(ts, key))} coordinates; the task space "
                    f"'{task_axes}' has p = {p}"
                )
        return Segment(np.array(ts.start) + offset, np.array(ts.end) + offset, ts.duration)
    need = 2 if ts.type == "circle" else 3
    if p != need:
        raise PinforceError(
            f"a {ts.type} trajectory needs a {need}-axis task space, but task_axes is '{task_axes}'"
            + ("; use type = 'circle3d'" if p == 3 else "")
        )
    if len(ts.center) != p:
        raise ScenarioError(f"trajectory.center has {len(ts.center)} coordinates; expected {p}")
    center = np.array(ts.center) + offset
    if ts.type == "circle":
        return CircleArc(center, ts.radius, start, sweep, ts.duration)
    return Circle3D(center, ts.normal, ts.radius, start, sweep, ts.duration)


def _environment(es: EnvironmentSpec, ts: TrajectorySpec, p: int) -> tuple[Environment, float, np.ndarray]:
    """The environment, the extra circle radius (circular wall) and the reference offset (plane)."""
    if es.type == "paper-model":
        return PaperForceModel(es.Ke, es.delta_Ke, p), 0.0, np.zeros(p)
    if es.type == "wall":
        if p != 2 or ts.type != "circle":
            raise PinforceError(
                "environment 'wall' is the circular wall around a 2-D circle; "
                "use type = 'plane' for a planar wall"
            )
        return (
            CircularWall(
                ts.center,
                ts.radius,
                es.Ke,
                es.delta_Ke,
                es.wall.damping,
                es.wall.friction,
                es.wall.slip_velocity,
            ),
            es.wall.depth,
            np.zeros(p),
        )
    if es.type == "plane":
        ps = es.plane
        if len(ps.point) != p or len(ps.normal) != p:
            raise ScenarioError(
                f"environment.plane.point and normal need {p} coordinates (the task space's), "
                f"got {len(ps.point)} and {len(ps.normal)}"
            )
        wall = PlaneWall(ps.point, ps.normal, es.Ke, es.delta_Ke, ps.damping, ps.friction, ps.slip_velocity)
        return wall, 0.0, -ps.depth * wall.normal
    return FreeSpace(p), 0.0, np.zeros(p)


def build(scenario: Scenario, allow_unstable: bool = False) -> Setup:
    """Load the robot, build trajectory, controller and environment, check (10), solve the start posture.

    Raises :class:`UnstableGains` if condition (10) is broken, unless allowed here
    or by ``simulation.allow_unstable``; :class:`~pinforce.errors.UnreachableTarget`
    naming the first point of the trajectory out of reach.
    """
    rs, ts, es = scenario.robot, scenario.trajectory, scenario.environment
    robot = load_robot(scenario)
    p = robot.p
    c = scenario.controller
    gains = RobustGains.from_values(p, c.Kp, c.Kv, c.Lambda, c.K, c.C)
    environment, extra_radius, offset = _environment(es, ts, p)
    condition = condition_10(gains.Kp, gains.Kv, environment.Ke, environment.delta_Ke)
    if not condition.holds and not (allow_unstable or scenario.simulation.allow_unstable):
        raise UnstableGains(f"{condition.describe()}; raise Kp or pass --allow-unstable to run anyway")
    if extra_radius:
        ts = dataclasses.replace(ts, radius=ts.radius + extra_radius)
    trajectory = _trajectory(ts, p, robot.task_axes, offset)
    seed = np.array(rs.start_posture) if rs.start_posture else np.zeros(robot.model.nq)
    if seed.shape != (robot.model.nq,):
        raise ScenarioError(
            f"robot.start_posture has {seed.size} entries; the robot has {robot.model.nq} joint coordinates"
        )
    q0 = solve_position_ik(robot, trajectory.sample(0.0).Xd, seed, max_iterations=rs.ik_max_iterations)
    check_reachable(robot, trajectory, q0, ts.duration)
    controller = build_controller(scenario, robot, environment, gains, q0)
    loop = ClosedLoop(robot, controller, environment, trajectory)
    return Setup(scenario, robot, loop, q0, condition, Lyapunov(gains, environment))


def build_controller(
    scenario: Scenario,
    robot: Robot,
    environment: Environment,
    gains: RobustGains,
    q0: np.ndarray | None = None,
) -> Controller:
    """The scenario's controller, wrapped in the decorators its [uncertainty] table asks for.

    ``gains`` are the validated Kp, Kv, Lambda, K, C of the [controller] table.
    With no uncertainty and ``type = "robust"`` this is the bare law (8).
    ``[controller.nullspace]`` adds the null-space posture term (:class:`NullSpacePosture`,
    with the controller's model of M) inside the decorators; its posture defaults to ``q0``.
    """
    c, u = scenario.controller, scenario.uncertainty
    p = robot.p
    model = robot if u.mass_scale == 1.0 else scaled_model(robot, u.mass_scale)
    controller: Controller
    if c.type == "robust":
        controller = RobustTrackingController(gains)
    elif c.type == "pd":
        controller = RobustTrackingController(RobustGains(gains.Kp, gains.Kv, gains.Lambda, 0.0, gains.C))
    elif c.type == "impedance":
        imp = ImpedanceGains.from_values(p, gains.Kp, gains.Kv, c.impedance.inertia)
        own_model = model if model is not robot else scaled_model(robot, 1.0)
        controller = ImpedanceController(imp, own_model, environment if c.impedance.force_feedback else None)
    elif c.type == "sliding-mode":
        sm = c.sliding_mode
        controller = SlidingModeController(
            SlidingModeGains.from_values(p, gains.Kp, gains.Kv, gains.Lambda, sm.eta, sm.boundary_layer)
        )
    elif c.type == "force-position":
        fp = c.force_position
        fp_gains = ForcePositionGains.from_values(
            p, gains.Kp, gains.Kv, fp.force_setpoint, fp.force_gain, fp.normal_damping
        )
        if isinstance(environment, PlaneWall):
            controller = ForcePositionController(fp_gains, environment, normal=-environment.normal)
        else:
            controller = ForcePositionController(fp_gains, environment, scenario.trajectory.center)
    else:  # pragma: no cover - rejected when the scenario is loaded
        raise ScenarioError(f"unknown controller type '{c.type}'; known: {', '.join(CONTROLLERS)}")
    if model is not robot and c.type != "impedance":
        controller = ModelGravity(controller, model)
    ns = c.nullspace
    if ns.enabled:
        posture = np.array(ns.posture) if ns.posture else q0
        if posture is None:
            raise ScenarioError("controller.nullspace.posture is empty and no start configuration was given")
        controller = NullSpacePosture(controller, model, posture, ns.Kp, ns.Kv)
    if (
        u.noise_q > 0.0 or u.noise_v > 0.0 or u.delay_steps > 0
    ) and scenario.simulation.control_period <= 0.0:
        raise ScenarioError(
            "measurement noise and delay act at control instants; set simulation.control_period > 0"
        )
    if u.noise_q < 0.0 or u.noise_v < 0.0:
        raise ScenarioError(f"uncertainty.noise_q and noise_v must be >= 0, got {u.noise_q}, {u.noise_v}")
    if u.noise_q > 0.0 or u.noise_v > 0.0:
        sensor = model if model is not robot else scaled_model(robot, 1.0)
        controller = NoisyMeasurement(controller, sensor, u.noise_q, u.noise_v, u.seed)
    if u.delay_steps < 0:
        raise ScenarioError(f"uncertainty.delay_steps must be >= 0, got {u.delay_steps}")
    if u.delay_steps > 0:
        controller = Delayed(controller, u.delay_steps)
    limits = torque_limits(scenario, robot)
    if limits is not None:
        controller = Saturated(controller, limits)
    return controller


def torque_limits(scenario: Scenario, robot: Robot) -> np.ndarray | None:
    """The actuator limits (n,) [N·m] the scenario asks for, or None."""
    u = scenario.uncertainty
    if u.torque_limit < 0.0:
        raise ScenarioError(f"uncertainty.torque_limit must be >= 0 (0 for none), got {u.torque_limit}")
    if u.use_effort_limits and u.torque_limit > 0.0:
        raise ScenarioError("give uncertainty.torque_limit or use_effort_limits, not both")
    if u.use_effort_limits:
        return robot.effort_limit
    if u.torque_limit > 0.0:
        return np.full(robot.n, u.torque_limit)
    return None
