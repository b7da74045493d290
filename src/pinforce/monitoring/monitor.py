"""The monitor, the passivity observer and the adaptive gains as decorators around a law.

:class:`Monitored` wraps the law inside the measurement noise and delay of
[uncertainty], so it sees the state the law sees; :class:`Sensing` wraps them, so its
:class:`ForceSensor` reads the force at the arm's true state (what a wrist sensor
measures), with its own noise, and delays it as the state is delayed. :class:`Observed`
wraps everything, so it sees the command as applied and the arm's current state. All
act once per control period; the values are terms of the run (``trajectory.npz``).
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING, Any

import numpy as np

from pinforce.control.base import Controller, ControllerDecorator, ControlOutput, Term
from pinforce.errors import ScenarioError
from pinforce.matrices import as_matrix
from pinforce.monitoring import adaptation, margin, passivity
from pinforce.monitoring.adaptation import GainSchedule
from pinforce.monitoring.estimators import Estimator, choose
from pinforce.monitoring.margin import margin_of
from pinforce.monitoring.passivity import PassivityObserver
from pinforce.robot.model import KinematicState
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference

if TYPE_CHECKING:
    from pinforce.context import ControllerContext
    from pinforce.scenario.load import Scenario


class ForceSensor:
    """F (p,) [N]: the environment's force at the true state, plus N(0, noise_F²) per axis, read
    ``delay`` control periods late (the oldest reading until there are enough)."""

    def __init__(self, environment: Environment, noise_F: float, seed: int, delay: int) -> None:
        self.environment = environment
        self.noise_F = float(noise_F)
        self.rng = np.random.default_rng(seed)
        self._readings: deque[np.ndarray] = deque(maxlen=delay + 1)

    def measure(self, state: KinematicState, ref: Reference) -> None:
        F = self.environment.compute_force(state.X, state.Xdot, ref)
        if self.noise_F > 0.0:
            F = F + self.noise_F * self.rng.standard_normal(len(F))
        self._readings.append(F)

    @property
    def F(self) -> np.ndarray:
        return self._readings[0]


class Sensing(ControllerDecorator):
    """The controller, with ``sensor`` reading the force at each call first."""

    def __init__(self, inner: Controller, sensor: ForceSensor) -> None:
        super().__init__(inner)
        self.sensor = sensor

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        self.sensor.measure(state, ref)
        return self.inner.compute(state, ref)


class Monitored(ControllerDecorator):
    """The law, with the stiffness estimated, the margin of (10) computed and, if a schedule is
    given, its gains raised (see :mod:`~pinforce.monitoring.adaptation`).

    Args:
        sensor: the force sensor, read by a :class:`Sensing` outside the noise and delay.
        Kp: the law's stiffness gain (p, p) [N/m]. confidence: z of the lower bound.
    """

    def __init__(
        self,
        inner: Controller,
        estimator: Estimator,
        sensor: ForceSensor,
        Kp: np.ndarray,
        confidence: float,
        schedule: GainSchedule | None = None,
    ) -> None:
        super().__init__(inner)
        self.estimator = estimator
        self.sensor = sensor
        self.environment = sensor.environment
        self.Kp = Kp
        self.confidence = float(confidence)
        self.schedule = schedule

    @property
    def terms(self) -> tuple[Term, ...]:
        added = adaptation.TERMS if self.schedule is not None else ()
        return (*self.inner.terms, *self.estimator.TERMS, *margin.TERMS, *added)

    @property
    def label(self) -> str:
        return f"{self.inner.label}, {'adaptive' if self.schedule is not None else 'monitored'}"

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        env = self.environment
        estimate = self.estimator.update(state, ref, self.sensor.F)
        m = margin_of(self.Kp, estimate, env.stiffness_at(state.X, ref), self.confidence)
        out = self.inner.compute(state, ref)
        if self.schedule is None:
            return ControlOutput(out.U, (*out.terms, *self.estimator.values(), *m))
        delta, scale = self.schedule.update(m.lower)
        U_adapt = self.schedule.command(state.J, ref.Xd - state.X, ref.Xd_dot - state.Xdot)
        m = m._replace(estimated=m.estimated + delta, lower=m.lower + delta, true=m.true + delta)
        values = (*self.estimator.values(), *m, U_adapt, delta, scale)
        return ControlOutput(out.U + U_adapt, (*out.terms, *values))


class Observed(ControllerDecorator):
    """The controller, with a passivity observer at its port and the environment's
    (:mod:`~pinforce.monitoring.passivity`); its energies are terms of the run."""

    def __init__(self, inner: Controller, environment: Environment, dt: float, window: float = 0.0) -> None:
        super().__init__(inner)
        self.observer = PassivityObserver(environment, dt, window)

    @property
    def terms(self) -> tuple[Term, ...]:
        return (*self.inner.terms, *passivity.TERMS)

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        out = self.inner.compute(state, ref)
        return ControlOutput(out.U, (*out.terms, *self.observer.update(state, ref, out.U)))


def _gain(scenario: Scenario, name: str, p: int) -> np.ndarray:
    params = scenario.controller.params
    if name not in params:
        raise ScenarioError(
            f"the monitor reads the law's gain {name} from [controller]; type "
            f"'{scenario.controller.name}' has no key '{name}'"
        )
    return as_matrix(f"controller.{name}", params[name], p)


def force_sensor(scenario: Scenario, environment: Environment) -> ForceSensor | None:
    """The monitor's force sensor, if [monitor] is on: its noise, and the state's delay."""
    mon = scenario.monitor
    if not mon.enabled:
        return None
    return ForceSensor(environment, mon.noise_F, mon.seed, scenario.uncertainty.delay_steps)


def sensing(controller: Controller, sensor: ForceSensor | None) -> Controller:
    """``controller`` wrapped in :class:`Sensing` if there is a sensor."""
    return controller if sensor is None else Sensing(controller, sensor)


def monitored(
    law: Controller, scenario: Scenario, context: ControllerContext, sensor: ForceSensor | None, dt: float
) -> Controller:
    """``law`` wrapped in :class:`Monitored` if there is a sensor ([monitor] is on); a
    :class:`ScenarioError` if the law does not declare condition (10), which the monitor watches."""
    mon, ad = scenario.monitor, scenario.adaptation
    if sensor is None:
        return law
    env = context.environment
    if not any(c.key == "condition_10" for c in law.preconditions(env)):
        raise ScenarioError(
            f"the monitor watches condition (10); {law.label} does not declare it (use robust or pd)"
        )
    p = context.robot.p
    Kp = _gain(scenario, "Kp", p)
    estimator = choose(mon.estimator, env, [scenario.folder]).from_params(mon, context, dt)
    schedule = None
    if ad.enabled:
        Kv = _gain(scenario, "Kv", p)
        schedule = GainSchedule(Kp, Kv, ad.margin, ad.Kp_max, ad.Kv_max, ad.rate, ad.keep_damping_ratio, dt)
    return Monitored(law, estimator, sensor, Kp, mon.confidence, schedule)


def observed(controller: Controller, scenario: Scenario, environment: Environment, dt: float) -> Controller:
    """``controller`` wrapped in :class:`Observed` if [passivity] asks for it."""
    pas = scenario.passivity
    return Observed(controller, environment, dt, pas.window) if pas.enabled else controller


def summary_params(scenario: Scenario) -> dict[str, Any]:
    """What the summary needs of the three tables."""
    return {name: dict(getattr(scenario, name)) for name in ("monitor", "passivity", "adaptation")}


class HeldAtCap(ControllerDecorator):
    """The law with the schedule's addition U_adapt at its caps, fixed: what the sampled loop
    must hold when the adaptation has raised the gains as far as it may."""

    def __init__(self, inner: Controller, schedule: GainSchedule) -> None:
        super().__init__(inner)
        self.schedule = schedule.at_cap()

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        out = self.inner.compute(state, ref)
        U_adapt = self.schedule.command(state.J, ref.Xd - state.X, ref.Xd_dot - state.Xdot)
        return ControlOutput(out.U + U_adapt, out.terms)


def at_cap(law: Controller, scenario: Scenario, context: ControllerContext) -> Controller | None:
    """``law`` with [adaptation]'s gains at their caps (:class:`HeldAtCap`), for the step-size
    preflight; None if the adaptation is off."""
    ad = scenario.adaptation
    if not ad.enabled:
        return None
    p, dt = context.robot.p, scenario.simulation.control_period
    schedule = GainSchedule(
        _gain(scenario, "Kp", p),
        _gain(scenario, "Kv", p),
        ad.margin,
        ad.Kp_max,
        ad.Kv_max,
        ad.rate,
        ad.keep_damping_ratio,
        dt,
    )
    return HeldAtCap(law, schedule)
