"""From a scenario's [controller] and [uncertainty] tables to a controller with its decorators.

Controller types (``controller.type``), all on the same Kp, Kv of the table:

- ``robust``: law (8)-(9) (Kp, Kv, Lambda, K, C);
- ``pd``: law (8) with K = 0, the classical Jᵀ PD plus gravity (stiffness control);
- ``impedance``: impedance control with inertia shaping, target stiffness Kp,
  damping Kv, inertia ``[controller.impedance] inertia``;
- ``sliding-mode``: PD plus η sat(s/φ) on s = ė + Λ e (``[controller.sliding_mode]``);
- ``force-position``: tangential PD (Kp, Kv) and a normal force setpoint
  (``[controller.force_position]``), about the trajectory's centre.

The uncertainty decorators (:mod:`pinforce.uncertainty`) wrap it, innermost first:
model error, measurement noise, delay, saturation.
"""

from __future__ import annotations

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
from pinforce.environments.base import Environment
from pinforce.errors import ScenarioError
from pinforce.gains import RobustGains
from pinforce.robot import Robot
from pinforce.uncertainty import Delayed, ModelGravity, NoisyMeasurement, Saturated, scaled_model

if TYPE_CHECKING:
    from pinforce.scenario import Scenario

CONTROLLERS = ("robust", "pd", "impedance", "sliding-mode", "force-position")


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
