"""The step-size preflight of a run: refuse a step or a control period the closed loop cannot take.

Before a run, :func:`check_step` linearises the closed loop along the reference and
along the start's transient, the loop simulated over its first 50 ms
(:mod:`pinforce.simulation.stability`), and finds the largest stable step of the
chosen integrator, or, under a zero-order hold, the largest stable control period
at the chosen step. Beyond it the run is refused with a step that works; within
:data:`SAFETY` of it, a warning. The law is linearised with its model error and
posture term, not with noise, delay or saturation, which a linearisation does not
capture.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from pinforce.errors import UnstableStep
from pinforce.simulation.loop import ClosedLoop
from pinforce.simulation.result import Result
from pinforce.simulation.stability import (
    TRANSIENT,
    largest_hold,
    largest_step,
    linearise,
    reference_states,
    transient_states,
)

SAMPLES = 20  # linearisations along the run, beside the start
TRANSIENT_SAMPLES = 6  # intervals along the start's transient: 7 states, every 8.3 ms of 50
DIAGNOSED = 10  # linearisations along a diverged run's own states
SAFETY = 0.7  # a step beyond this fraction of the limit draws a warning
NICE = (1.0, 2.0, 2.5, 4.0, 5.0)  # the mantissas of a suggested step


class StepWarning(UserWarning):
    """The step or the control period is close to the stable limit."""


class StepCheck(NamedTuple):
    """What the preflight found: the limit of the step (or of the period) and where it binds."""

    integrator: str
    dt: float  # [s], as asked
    control_period: float | None  # [s], as asked; None for a continuous law
    dt_max: float  # [s], the largest stable step of the continuous law (nan under a hold)
    period_max: float | None  # [s], the largest stable period at dt under a hold
    t_worst: float  # [s], where the limit binds
    fastest_mode: float  # [1/s], |λ| of the closed loop's fastest mode there
    binding: str = "reference"  # where: "reference" (its IK postures) or "transient" (the start's)
    delay_steps: int = 0  # control periods the law's measurement is late (uncertainty.delay_steps)

    @property
    def limit(self) -> float:
        """The limit of what was asked: the step, or the control period under a hold [s]."""
        return self.dt_max if self.control_period is None else float(self.period_max or 0.0)

    @property
    def asked(self) -> float:
        return self.dt if self.control_period is None else self.control_period

    def summary(self) -> dict[str, Any]:
        return {
            "integrator": self.integrator,
            "dt_max_s": self.dt_max,
            "control_period_max_s": self.period_max,
            "binding_at_s": self.t_worst,
            "binding_on": self.binding,
            "delay_steps": self.delay_steps,
            "fastest_mode_per_s": self.fastest_mode,
        }


def check_step(
    loop: ClosedLoop,
    q0: np.ndarray,
    *,
    duration: float,
    dt: float,
    integrator: str,
    control_period: float | None,
    states: Sequence[tuple[float, np.ndarray, np.ndarray]] = (),
    delay_steps: int = 0,
) -> StepCheck:
    """The limit of dt (or of the control period) over :data:`SAMPLES` instants of the reference, or
    over ``states`` (t, q, q̇) if given (:func:`~pinforce.simulation.stability.reference_states`),
    and over :data:`TRANSIENT_SAMPLES` + 1 states of the start's transient
    (:func:`~pinforce.simulation.stability.transient_states`): the loop from rest at q0.

    Under a hold the search stops at four times the asked period: a limit reported
    as that is a lower bound. A measurement ``delay_steps`` periods late (which needs a hold)
    is in the period's map (:func:`~pinforce.simulation.stability.period_map`).
    """
    hold_every = 0 if control_period is None else round(control_period / dt)
    sources = (
        ("reference", states or reference_states(loop, q0, duration, SAMPLES)),
        ("transient", transient_states(loop, q0, min(duration, TRANSIENT), TRANSIENT_SAMPLES, dt)),
    )
    limits = []  # (limit, t, |λ|, where)
    for where, found in sources:
        for t, q, v in found:
            lin = linearise(loop, t, q, v)
            if hold_every:
                limit = largest_hold(lin, dt, integrator, 4 * hold_every, delay_steps) * dt
            else:
                limit = largest_step(lin, integrator, upper=duration)
            limits.append((limit, t, abs(lin.fastest()), where))
    limit, t, lam, where = min(limits)
    return StepCheck(
        integrator,
        dt,
        control_period,
        math.nan if hold_every else limit,
        limit if hold_every else None,
        t,
        lam,
        where,
        delay_steps if hold_every else 0,
    )


def suggest(limit: float, *spans: float) -> float:
    """The largest 1, 2, 2.5, 4 or 5 × 10ᵏ s at most :data:`SAFETY` × ``limit`` that divides every span."""
    target = SAFETY * limit
    if not target > 0.0:
        return 0.0
    for k in range(math.floor(math.log10(target)), math.floor(math.log10(target)) - 4, -1):
        for mantissa in reversed(NICE):
            step = mantissa * 10.0**k
            whole = all(abs(s / step - round(s / step)) < 1e-9 * max(s / step, 1.0) for s in spans)
            if step <= target and whole:
                return step
    return target


def enforce(check: StepCheck, duration: float) -> None:
    """Raise :class:`UnstableStep` beyond the limit, with a value that works; warn within :data:`SAFETY`."""
    mode = f"|λ| = {check.fastest_mode:.4g} 1/s"
    on = ", in the start's transient" if check.binding == "transient" else ""
    where = f"the closed loop's fastest mode, {mode}, binds at t = {check.t_worst:.3g} s{on}"
    if check.control_period is None:
        what = f"simulation.dt = {check.dt:g} s"
        limit = f"the largest stable step of {check.integrator} here is about {check.dt_max:.3g} s"
        step = suggest(check.dt_max, duration)
        fix = f"set simulation.dt = {step:g}" if step > 0.0 else "lower simulation.dt, or soften the gains"
    else:
        period = check.control_period
        what = f"simulation.control_period = {period:g} s ({1.0 / period:.4g} Hz)"
        late = check.delay_steps
        lateness = f", its measurement {late} period{'s' if late > 1 else ''} late," if late else ""
        if check.limit > 0.0:
            limit = (
                f"the largest stable period of the held law{lateness} at dt = {check.dt:g} s "
                f"is {check.limit:g} s"
            )
            steps = max(1, math.floor(SAFETY * check.limit / check.dt + 1e-9))
            fix = f"set simulation.control_period = {steps * check.dt:g}"
        else:
            limit = f"even a command held for one step of dt = {check.dt:g} s{lateness} is unstable"
            fix = "lower simulation.dt"
    if check.asked > check.limit * (1.0 + 1e-9):
        raise UnstableStep(
            f"{what} is unstable: {limit} ({where}); {fix}, or pass --allow-unstable to run anyway"
        )
    if check.asked > SAFETY * check.limit:
        warnings.warn(
            f"{what} is within {1.0 - SAFETY:.0%} of the stable limit: {limit} ({where})",
            StepWarning,
            stacklevel=2,
        )


def diagnose(loop: ClosedLoop, result: Result, control_period: float | None) -> str:
    """Whether a diverged run's step was beyond the limit of the loop linearised along its own states:
    a clause for its message, or "" if it was not (then the loop itself is unstable).

    The states are :data:`DIAGNOSED` samples spread over the run and as many in the 30
    steps before the last 10, where a step beyond the limit grows its error, leaving
    out the last 10, which the divergence has already distorted. A redundant arm's
    self-motion can take the posture far from the reference's, and with it the limit
    that :func:`check_step` predicted.
    """
    end = len(result.t) - 11
    if end < 1:
        return ""
    hold_every = 0 if control_period is None else round(control_period / result.dt)
    spread = np.linspace(0, end, DIAGNOSED)
    late = np.linspace(max(end - 30, 0), end, DIAGNOSED)
    limits = []
    for k in np.unique(np.concatenate((spread, late)).astype(int)):
        lin = linearise(loop, float(result.t[k]), result.q[k], result.v[k])
        if hold_every:
            limits.append(largest_hold(lin, result.dt, result.integrator, hold_every) * result.dt)
        else:
            limits.append(largest_step(lin, result.integrator, upper=1.0))
    limit, asked = min(limits), (control_period or result.dt)
    if asked <= limit:
        return ""
    what = "control period" if hold_every else "step"
    return (
        f"; the closed loop linearised along this run allows a {what} of at most {limit:.3g} s, "
        f"below the {asked:g} s asked"
    )
