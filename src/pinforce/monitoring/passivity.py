"""A passivity observer (Hannaford & Ryu 2002): the energy that flows through an interaction port.

The observer of a one-port sums, at each sample, the power it absorbs,

    E(n) = Δt Σₖ₌₀ⁿ f(k)ᵀ v(k)                                  [J]

and the port is passive as long as E(n) ≥ 0 (from rest, nothing stored): it never
returns more energy than it was given. It needs no model of what is behind the port.
Two ports here, both in task space, measured at the arm (the command U as applied,
the current state), so the law's measurement delay and hold are inside the network
it watches:

- the **controller port**: f_c, the task force of the command (Jᵀ f_c = U − G), against
  the error rate ė = Ẋd − Ẋ. Law (8) with fixed Xd, Kp, Kv absorbs
  f_cᵀė = d/dt(½ eᵀKp e) + ėᵀKv ė + K|σ||ė|² ≥ 0 on average, moving reference or not;
  delay and sampling make it generate energy, which condition (10) cannot see.
- the **environment port**: a wall is passive in absolute coordinates, power Fᵀ Ẋ (it
  only stores ½kδ² and dissipates). Force model (7), F = (Ke + ΔKe)(Xd − X), is a spring
  anchored at the moving Xd that pushes away from it: in error coordinates it absorbs
  Fᵀ(Ẋ − Ẋd) = −d/dt(½ eᵀ(Ke + ΔKe) e), a source of energy by construction.

What is watched (``E_observed``): for a passive environment the controller port
alone; for an active one (model (7)) the network of controller and environment
together, whose energy is d/dt(½ eᵀ K1 e) + dissipation with K1 = Kp − Ke − ΔKe,
non-negative for every motion exactly when condition (10) holds. Its warning is
E_observed < −``energy_threshold``. This is an observer only (no passivity controller).
It runs at the control rate; :func:`observed_at_every_step` runs the same observer after
the run on every recorded step (the integration step, with the command as held), which
is what an observer in a faster servo loop would see of a held or delayed law.

Summed from the start, dissipation banked early hides energy generated later. With
``window`` > 0 [s] the observer forgets, E(n) = λ E(n−1) + Δt f(n)ᵀv(n) with
λ = exp(−Δt / window): it then sees the net energy of the recent past (and may flag
stored energy given back, which a passive port does too).
"""

from __future__ import annotations

import math

import numpy as np

from pinforce.control.base import Term
from pinforce.robot.model import KinematicState, Robot
from pinforce.simulation.result import Result
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference

TERMS = (
    Term("E_controller", "J", "energy absorbed at the controller port, Δt Σ f_cᵀ ė", "1"),
    Term("E_environment", "J", "energy absorbed at the environment port", "1"),
    Term("E_observed", "J", "the energy watched: controller port, plus the environment if active", "1"),
)


class PassivityObserver:
    """Integrates the energy through the controller and environment ports, once per control period
    dt [s], forgetting with the time constant ``window`` [s] if it is > 0."""

    def __init__(self, environment: Environment, dt: float, window: float = 0.0) -> None:
        self.environment = environment
        self.dt = float(dt)
        self.forgetting = math.exp(-dt / window) if window > 0.0 else 1.0
        self.active_environment = not environment.passive
        self.E_controller = 0.0
        self.E_environment = 0.0

    def update(self, state: KinematicState, ref: Reference, U: np.ndarray) -> tuple[float, float, float]:
        """Add one sample: the applied command U (n,) [N·m] at the state; the three energies [J]."""
        f_c = np.linalg.lstsq(state.J.T, U - state.G, rcond=None)[0]  # Jᵀ f_c = U − G
        F = self.environment.compute_force(state.X, state.Xdot, ref)
        e_dot = ref.Xd_dot - state.Xdot
        lam = self.forgetting
        self.E_controller = lam * self.E_controller + self.dt * float(f_c.dot(e_dot))
        velocity = -e_dot if self.active_environment else state.Xdot
        self.E_environment = lam * self.E_environment + self.dt * float(F.dot(velocity))
        observed = self.E_controller + (self.E_environment if self.active_environment else 0.0)
        return self.E_controller, self.E_environment, observed


def observed_at_every_step(result: Result, robot: Robot, environment: Environment) -> np.ndarray:
    """E_observed (N,) [J] of :class:`PassivityObserver`, summed at every recorded sample (the
    integration step) from the recorded command, state, reference and force."""
    dt = result.dt
    active = not environment.passive
    E, out = 0.0, np.empty(len(result.t))
    for k in range(len(result.t)):
        state = robot.update(result.q[k], result.v[k])
        f_c = np.linalg.lstsq(state.J.T, result.U[k] - state.G, rcond=None)[0]
        e_dot = result.Xd_dot[k] - result.Xdot[k]
        E += dt * float(f_c.dot(e_dot))
        if active:
            E -= dt * float(result.F[k].dot(e_dot))
        out[k] = E
    return out
