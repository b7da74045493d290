"""From a checked scenario to the objects of a run, in the order of the data flow.

robot → trajectory → environment (which may take its geometry from the trajectory,
and presses the reference into itself) → start posture by inverse kinematics →
controller (from its own type's ``from_params``) → its preconditions → its model
error and posture term ([controller.nullspace]) → the step-size preflight
(:mod:`pinforce.scenario.preflight`) → the decorators of [monitor] and [adaptation],
[uncertainty] and [passivity], innermost first: the monitor, noise, delay, the
monitor's force sensor, saturation, the passivity observer → the plant
([plant], where the torques go). Nothing here knows a type.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from pinforce.context import ControllerContext, EnvironmentContext, PlantContext, TrajectoryContext
from pinforce.control.base import Controller, Precondition
from pinforce.control.lyapunov import Lyapunov
from pinforce.control.nullspace import NullSpacePosture
from pinforce.control.uncertainty import Delayed, ModelGravity, NoisyMeasurement, Saturated, scaled_model
from pinforce.errors import ScenarioError, UnstableGains, UnstableStep
from pinforce.monitoring.monitor import at_cap, force_sensor, monitored, observed, sensing
from pinforce.plants.base import Plant
from pinforce.robot.model import Robot
from pinforce.robot.payload import with_payload
from pinforce.robot.reach import check_reachable, solve_task_ik
from pinforce.scenario.load import Scenario, warn_ignored
from pinforce.scenario.preflight import SAMPLES, StepCheck, StepWarning, check_step, enforce
from pinforce.simulation.loop import ClosedLoop, NonFiniteCommand
from pinforce.simulation.stability import reference_states
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Trajectory
from pinforce.world.trajectories.oriented import Oriented, orientation_of


def check_command_shape(
    law: Controller, name: str, robot: Robot, q0: np.ndarray, trajectory: Trajectory
) -> None:
    """A plug-in law's command at the start, (q0, 0) and Xd(0), must have shape (n,): else one line
    (exit status 2) before any step and any torque. The law evaluated is a copy, so that a law with a
    state starts the run as built; pinforce's own laws, known to give (n,), are not evaluated."""
    if ":" not in name:
        return
    import copy

    U = np.asarray(copy.deepcopy(law).compute(robot.update(q0, np.zeros(robot.n)), trajectory.sample(0.0)).U)
    if U.shape != (robot.n,):
        raise ScenarioError(
            f"the law '{name}' returns a command of shape {U.shape}; it must be ({robot.n},), one torque "
            "per joint: fix its compute"
        )


@dataclass
class Setup:
    """Everything a run needs, built from a scenario."""

    scenario: Scenario
    robot: Robot
    loop: ClosedLoop
    q0: np.ndarray
    preconditions: list[Precondition]
    lyapunov: Lyapunov | None
    linear_loop: ClosedLoop | None = None  # what the step-size preflight linearises
    step: StepCheck | None = None  # the step-size preflight, unless instability was allowed
    plant: Plant | None = None  # where the torques go ([plant]); built last, once the run is accepted

    @property
    def environment(self) -> Environment:
        return self.loop.environment

    @property
    def controller(self) -> Controller:
        return self.loop.controller


def load_robot(scenario: Scenario) -> Robot:
    """The scenario's robot: a URDF file (meshes found through package dirs), its text if the scenario
    carries it, a catalogue arm by name, or the arm of a MuJoCo scene (MJCF)."""
    from pinforce.robot.catalog import load_arm
    from pinforce.robot.mjcf import mjcf_source

    rs = scenario.robot
    locked = rs.locked_joints
    if rs.name:
        axes = rs.task_axes or ("xyz" if rs.rotation_axes else "")
        robot = load_arm(rs.name, rs.end_effector, axes, locked)
    elif rs.mjcf:
        robot = Robot.from_source(
            mjcf_source(scenario.resolve(rs.mjcf), locked), rs.end_effector, rs.task_axes or "xyz"
        )
    elif scenario.urdf_text is not None:
        text = scenario.urdf_text
        robot = Robot.from_urdf_text(text, rs.end_effector, rs.task_axes or "xyz", rs.urdf, locked)
    else:
        package_dirs = [str(scenario.resolve(d)) for d in rs.package_dirs]
        robot = Robot.from_urdf(
            scenario.resolve(rs.urdf), rs.end_effector, rs.task_axes or "xyz", package_dirs, locked
        )
    robot = with_payload(robot, rs.payload)
    return robot.with_rotation(rs.rotation_axes) if rs.rotation_axes else robot


def task_trajectory(scenario: Scenario, robot: Robot, pressed: Trajectory, given: Trajectory) -> Trajectory:
    """The reference of the run: the ``pressed`` position, and for a pose task the orientation of
    [trajectory.orientation] along the ``given`` motion's time law."""
    if not robot.r:
        return pressed
    return Oriented(pressed, orientation_of(scenario.orientation, given))


def build(scenario: Scenario, allow_unstable: bool = False) -> Setup:
    """Build the run; refuse it if the chosen law declares itself unstable here.

    Warns of the keys the chosen types do not read (:func:`~pinforce.scenario.load.warn_ignored`).
    Raises :class:`UnstableGains` if a precondition of the law (condition (10) for
    law (8)) is broken, and :class:`~pinforce.errors.UnstableStep` if the step or the
    control period is beyond the linearised closed loop's limit, unless allowed here
    or by ``simulation.allow_unstable``;
    :class:`~pinforce.errors.UnreachableTarget` naming the first point of the
    trajectory out of reach.
    """
    s = scenario
    robot = load_robot(s)
    given = s.trajectory.cls.from_params(s.trajectory.params, TrajectoryContext(robot, s.folder))
    environment = build_environment(s, robot, given)
    trajectory = task_trajectory(s, robot, environment.press(given), given)
    seed = np.array(s.robot.start_posture) if s.robot.start_posture else np.zeros(robot.model.nq)
    if seed.shape != (robot.model.nq,):
        raise ScenarioError(
            f"robot.start_posture has {seed.size} entries; the robot has {robot.model.nq} joint coordinates"
        )
    q0 = solve_task_ik(robot, trajectory.sample(0.0), seed, max_iterations=s.robot.ik_max_iterations)
    path = check_reachable(robot, trajectory, q0, trajectory.duration)
    model = scaled_model(robot, s.uncertainty.mass_scale)
    context = ControllerContext(robot, s.folder, trajectory, environment, model, q0)
    law, preconditions = build_law(s, context, allow_unstable)
    check_command_shape(law, s.controller.name, robot, q0, trajectory)
    modelled = with_model(law, s, model, q0)
    controller = decorate(modelled, s, robot, model, context)
    check_memory(s, robot, controller)
    linear = ClosedLoop(robot, with_model(law.linear_part(), s, model, q0), environment, trajectory)
    step = None
    if not (allow_unstable or s.simulation.allow_unstable):
        try:
            states = reference_states(linear, q0, s.simulation.duration, SAMPLES, path=path)
            step = scenario_step(linear, q0, s, states)
            enforce(step, s.simulation.duration)
            capped = at_cap(linear.controller, s, context)
            if capped is not None:
                check_cap(ClosedLoop(robot, capped, environment, trajectory), q0, s, states)
        except NonFiniteCommand as exc:  # the run will diverge there, and say so (exit status 1)
            warnings.warn(
                f"the step-size preflight cannot linearise the closed loop: {exc}", StepWarning, stacklevel=2
            )
            step = None
    loop = ClosedLoop(robot, controller, environment, trajectory)
    plant = build_plant(s, PlantContext(robot, s.folder, trajectory, environment, model, q0, s.simulation))
    warn_ignored(s)  # the run goes ahead: the keys it does not read, in one line
    return Setup(s, robot, loop, q0, preconditions, law.lyapunov(environment), linear, step, plant)


def build_plant(scenario: Scenario, context: PlantContext) -> Plant:
    """The scenario's plant ([plant], pinforce's own by default), from its type's ``from_params``."""
    p = scenario.plant
    return p.cls.from_params(p.params, context)


def build_environment(scenario: Scenario, robot: Robot, given: Trajectory) -> Environment:
    """The scenario's environment, which may take its geometry from the ``given`` trajectory."""
    e = scenario.environment
    return e.cls.from_params(e.params, EnvironmentContext(robot, scenario.folder, given))


def build_law(
    scenario: Scenario, context: ControllerContext, allow_unstable: bool = False
) -> tuple[Controller, list[Precondition]]:
    """The scenario's law and its preconditions; :class:`UnstableGains` if one is broken, unless allowed
    here or by ``simulation.allow_unstable``."""
    s = scenario
    law: Controller = s.controller.cls.from_params(s.controller.params, context)
    preconditions = law.preconditions(context.environment)
    broken = [c for c in preconditions if not c.holds]
    if broken and not (allow_unstable or s.simulation.allow_unstable):
        c = broken[0]
        raise UnstableGains(f"{c.describe()}; {c.hint} or pass --allow-unstable to run anyway")
    return law, preconditions


def scenario_step(
    loop: ClosedLoop, q0: np.ndarray, scenario: Scenario, states: list[tuple[float, np.ndarray, np.ndarray]]
) -> StepCheck:
    """The step-size preflight of ``loop`` at the scenario's step, integrator and control period, over
    the reference ``states``."""
    sim = scenario.simulation
    return check_step(
        loop,
        q0,
        duration=sim.duration,
        dt=sim.dt,
        integrator=sim.integrator,
        control_period=sim.control_period or None,
        states=states,
        delay_steps=scenario.uncertainty.delay_steps,
    )


def check_cap(
    loop: ClosedLoop, q0: np.ndarray, scenario: Scenario, states: list[tuple[float, np.ndarray, np.ndarray]]
) -> None:
    """The step-size preflight at the largest gains [adaptation] may reach: an
    :class:`~pinforce.errors.UnstableStep` naming the caps if the sampled loop cannot hold them."""
    sim, ad = scenario.simulation, scenario.adaptation
    step = scenario_step(loop, q0, scenario, states)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", StepWarning)
            enforce(step, sim.duration)
    except UnstableStep as exc:
        reason = str(exc).removesuffix(", or pass --allow-unstable to run anyway")
        raise UnstableStep(
            f"at the gains [adaptation] may reach (Kp_max = {ad.Kp_max:g} N/m, Kv_max = {ad.Kv_max:g} "
            f"N·s/m), {reason}; or lower adaptation.Kp_max and Kv_max, or pass --allow-unstable"
        ) from None


def with_model(law: Controller, scenario: Scenario, model: Robot, q0: np.ndarray) -> Controller:
    """The law with what is part of the controller: its model of the robot (``model``, the masses
    scaled under model error) and the posture term of [controller.nullspace], whose posture
    defaults to the start configuration ``q0``."""
    u, ns = scenario.uncertainty, scenario.nullspace
    controller = law
    if u.mass_scale != 1.0:
        controller = ModelGravity(controller, model)
    if ns.enabled:
        posture = np.array(ns.posture) if ns.posture else q0
        controller = NullSpacePosture(controller, model, posture, ns.Kp, ns.Kv)
    return controller


def decorate(
    controller: Controller, scenario: Scenario, robot: Robot, model: Robot, context: ControllerContext
) -> Controller:
    """The controller wrapped in what [monitor], [adaptation], [uncertainty] and [passivity] ask for
    between it and the arm, innermost first: the monitor (which sees the measured state),
    measurement noise (through the controller's ``model``), delay, the monitor's force sensor
    (the true state's force, delayed alike), saturation, the passivity observer (which sees
    the applied command)."""
    u = scenario.uncertainty
    period = scenario.simulation.control_period
    sensor = force_sensor(scenario, context.environment)
    controller = monitored(controller, scenario, context, sensor, period)
    if u.noise_q > 0.0 or u.noise_v > 0.0:
        controller = NoisyMeasurement(controller, model, u.noise_q, u.noise_v, u.seed)
    if u.delay_steps > 0:
        controller = Delayed(controller, u.delay_steps, scaled_model(robot, 1.0), context.q0)
    controller = sensing(controller, sensor)
    limits = torque_limits(scenario, robot)
    if limits is not None:
        controller = Saturated(controller, limits)
    return observed(controller, scenario, context.environment, period)


def check_memory(scenario: Scenario, robot: Robot, controller: Controller) -> None:
    """Refuse a run whose recorded arrays would pass ``simulation.memory_budget_gib``.

    Every step is recorded (no decimation: the figures of merit, the viewer and the
    reference comparisons need every sample), so the estimate is exact up to V:
    samples x (t, T, V, 3n for q, q̇, U, 3p for X, Ẋ, F, the law's terms, and the reference
    sampled ahead: 3p for Xd, Ẋd, Ẍd at t, and again at t + h/2 and t + h for RK4) x 8 bytes.
    """
    sim = scenario.simulation
    n, p = robot.n, robot.p
    sizes = {"n": n, "p": p, "task": robot.task_dim, "1": 1}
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
