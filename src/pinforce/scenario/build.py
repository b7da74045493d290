"""From a checked scenario to the objects of a run, in the order of the data flow.

robot → trajectory → environment (which may take its geometry from the trajectory,
and presses the reference into itself) → start posture by inverse kinematics →
controller (from its own type's ``from_params``) → its preconditions → the
decorators of [controller.nullspace] and [uncertainty], innermost first: model
error, the posture term, noise, delay, saturation. Nothing here knows a type.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinforce.context import ControllerContext, EnvironmentContext, TrajectoryContext
from pinforce.control.base import Controller, Precondition
from pinforce.control.lyapunov import Lyapunov
from pinforce.control.nullspace import NullSpacePosture
from pinforce.control.uncertainty import Delayed, ModelGravity, NoisyMeasurement, Saturated, scaled_model
from pinforce.errors import ScenarioError, UnstableGains
from pinforce.robot.ik import check_reachable, solve_position_ik
from pinforce.robot.model import Robot
from pinforce.scenario.load import Scenario
from pinforce.simulation.loop import ClosedLoop
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Trajectory


@dataclass
class Setup:
    """Everything a run needs, built from a scenario."""

    scenario: Scenario
    robot: Robot
    loop: ClosedLoop
    q0: np.ndarray
    preconditions: list[Precondition]
    lyapunov: Lyapunov | None

    @property
    def environment(self) -> Environment:
        return self.loop.environment

    @property
    def controller(self) -> Controller:
        return self.loop.controller


def load_robot(scenario: Scenario) -> Robot:
    """The scenario's robot: a URDF file (meshes found through package dirs), its text if the scenario
    carries it, or a catalogue arm by name."""
    from pinforce.robot.catalog import load_arm

    rs = scenario.robot
    if rs.name:
        return load_arm(rs.name, rs.end_effector, rs.task_axes)
    if scenario.urdf_text is not None:
        return Robot.from_urdf_text(scenario.urdf_text, rs.end_effector, rs.task_axes or "xyz", rs.urdf)
    package_dirs = [str(scenario.resolve(d)) for d in rs.package_dirs]
    return Robot.from_urdf(scenario.resolve(rs.urdf), rs.end_effector, rs.task_axes or "xyz", package_dirs)


def build(scenario: Scenario, allow_unstable: bool = False) -> Setup:
    """Build the run; refuse it if the chosen law declares itself unstable here.

    Raises :class:`UnstableGains` if a precondition of the law (condition (10) for
    law (8)) is broken, unless allowed here or by ``simulation.allow_unstable``;
    :class:`~pinforce.errors.UnreachableTarget` naming the first point of the
    trajectory out of reach.
    """
    s = scenario
    robot = load_robot(s)
    given = s.trajectory.cls.from_params(s.trajectory.params, TrajectoryContext(robot, s.folder))
    environment = build_environment(s, robot, given)
    trajectory = environment.press(given)
    seed = np.array(s.robot.start_posture) if s.robot.start_posture else np.zeros(robot.model.nq)
    if seed.shape != (robot.model.nq,):
        raise ScenarioError(
            f"robot.start_posture has {seed.size} entries; the robot has {robot.model.nq} joint coordinates"
        )
    q0 = solve_position_ik(robot, trajectory.sample(0.0).Xd, seed, max_iterations=s.robot.ik_max_iterations)
    check_reachable(robot, trajectory, q0, trajectory.duration)
    model = scaled_model(robot, s.uncertainty.mass_scale)
    law, preconditions = build_law(s, robot, trajectory, environment, model, q0, allow_unstable)
    controller = decorate(law, s, robot, model, q0)
    check_memory(s, robot, controller)
    loop = ClosedLoop(robot, controller, environment, trajectory)
    return Setup(s, robot, loop, q0, preconditions, law.lyapunov(environment))


def build_environment(scenario: Scenario, robot: Robot, given: Trajectory) -> Environment:
    """The scenario's environment, which may take its geometry from the ``given`` trajectory."""
    e = scenario.environment
    return e.cls.from_params(e.params, EnvironmentContext(robot, scenario.folder, given))


def build_law(
    scenario: Scenario,
    robot: Robot,
    trajectory: Trajectory,
    environment: Environment,
    model: Robot,
    q0: np.ndarray,
    allow_unstable: bool = False,
) -> tuple[Controller, list[Precondition]]:
    """The scenario's law and its preconditions; :class:`UnstableGains` if one is broken, unless allowed
    here or by ``simulation.allow_unstable``."""
    s = scenario
    context = ControllerContext(robot, s.folder, trajectory, environment, model, q0)
    law: Controller = s.controller.cls.from_params(s.controller.params, context)
    preconditions = law.preconditions(environment)
    broken = [c for c in preconditions if not c.holds]
    if broken and not (allow_unstable or s.simulation.allow_unstable):
        c = broken[0]
        raise UnstableGains(f"{c.describe()}; {c.hint} or pass --allow-unstable to run anyway")
    return law, preconditions


def wrappers(scenario: Scenario) -> list[str]:
    """What [controller.nullspace] and [uncertainty] wrap the law in (:func:`decorate`), innermost first."""
    u, ns = scenario.uncertainty, scenario.nullspace
    asked = (
        ("model error", u.mass_scale != 1.0),
        ("null-space posture", ns.enabled),
        ("noise", u.noise_q > 0.0 or u.noise_v > 0.0),
        ("delay", u.delay_steps > 0),
        ("saturation", u.use_effort_limits or u.torque_limit > 0.0),
    )
    return [name for name, on in asked if on]


def decorate(law: Controller, scenario: Scenario, robot: Robot, model: Robot, q0: np.ndarray) -> Controller:
    """The law wrapped in what [controller.nullspace] and [uncertainty] ask for, innermost first.

    ``model`` is the controller's model of the robot (its masses scaled under model error);
    the posture term's posture defaults to the start configuration ``q0``.
    """
    u, ns = scenario.uncertainty, scenario.nullspace
    asked = wrappers(scenario)
    controller = law
    if "model error" in asked:
        controller = ModelGravity(controller, model)
    if "null-space posture" in asked:
        posture = np.array(ns.posture) if ns.posture else q0
        controller = NullSpacePosture(controller, model, posture, ns.Kp, ns.Kv)
    if "noise" in asked:
        controller = NoisyMeasurement(controller, model, u.noise_q, u.noise_v, u.seed)
    if "delay" in asked:
        controller = Delayed(controller, u.delay_steps)
    limits = torque_limits(scenario, robot)
    if limits is not None:
        controller = Saturated(controller, limits)
    return controller


def check_memory(scenario: Scenario, robot: Robot, controller: Controller) -> None:
    """Refuse a run whose recorded arrays would pass ``simulation.memory_budget_gib``.

    Every step is recorded (no decimation: the figures of merit, the viewer and the
    reference comparisons need every sample), so the estimate is exact up to V:
    samples x (t, T, V, 3n for q, q̇, U, 3p for X, Ẋ, F, the law's terms, and the reference
    sampled ahead: 3p for Xd, Ẋd, Ẍd at t, and again at t + h/2 and t + h for RK4) x 8 bytes.
    """
    sim = scenario.simulation
    n, p = robot.n, robot.p
    sizes = {"n": n, "p": p, "1": 1}
    grids = 3 if sim.integrator == "rk4" else 1
    per_sample = 3 + 3 * n + 3 * p + 3 * p * grids + sum(sizes[t.size] for t in controller.terms)
    samples = round(sim.duration / sim.dt) + 1
    gib = samples * per_sample * 8 / 2**30
    if gib > sim.memory_budget_gib:
        raise ScenarioError(
            f"the run would record about {gib:.3g} GiB ({samples} samples x {per_sample} values), beyond "
            f"simulation.memory_budget_gib = {sim.memory_budget_gib:g}; shorten simulation.duration, "
            "raise simulation.dt or raise the budget"
        )


def torque_limits(scenario: Scenario, robot: Robot) -> np.ndarray | None:
    """The actuator limits (n,) [N·m] the scenario asks for, or None."""
    u = scenario.uncertainty
    if u.use_effort_limits:
        return robot.effort_limit
    if u.torque_limit > 0.0:
        return np.full(robot.n, u.torque_limit)
    return None
