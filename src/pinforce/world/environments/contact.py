"""What the walls share: the checks of a surface's coefficients, and regularised Coulomb friction."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pinforce import ops
from pinforce.errors import PinforceError
from pinforce.schema import Key


def surface_keys(depth: float) -> tuple[Key, ...]:
    """The keys of a spring-damper wall's surface, the reference ``depth`` [m] inside it by default."""
    return (
        Key(
            "depth",
            "number",
            depth,
            "m",
            "the reference lies this far beyond the surface",
            minimum=0.0,
            maximum=10.0,
        ),
        Key("damping", "number", 5.0, "N·s/m", "normal damping b", minimum=0.0, maximum=1e7),
        Key(
            "friction", "number", 0.0, "", "Coulomb coefficient μ; 0: frictionless", minimum=0.0, maximum=10.0
        ),
        Key(
            "slip_velocity",
            "number",
            0.01,
            "m/s",
            "regularisation of friction",
            minimum=0.0,
            exclusive=True,
            maximum=100.0,
        ),
    )


SURFACE = ("damping", "friction", "slip_velocity", "depth")
SURFACE_NUMBERS = ("Ke", "delta_Ke", "damping", "friction", "slip_velocity")
"""A wall's keys that change only its numbers; not ``depth``, which moves the reference it presses."""


def surface_values(source: Any) -> dict[str, float]:
    """The values of :func:`surface_keys` by name, from a wall's checked table or from a wall."""
    return {name: getattr(source, name) for name in SURFACE}


def check_surface(damping: float, friction: float, slip_velocity: float) -> tuple[float, float, float]:
    """A wall's damping b ≥ 0, friction μ ≥ 0 and slip velocity v_s > 0 as floats,
    or a :class:`PinforceError` saying which is wrong."""
    if not damping >= 0.0:
        raise PinforceError(f"wall damping must be >= 0, got {damping}")
    if not (math.isfinite(friction) and friction >= 0.0):
        raise PinforceError(f"wall friction coefficient must be >= 0, got {friction}")
    if not (math.isfinite(slip_velocity) and slip_velocity > 0.0):
        raise PinforceError(f"wall slip velocity must be > 0 [m/s], got {slip_velocity}")
    return float(damping), float(friction), float(slip_velocity)


def friction_force(
    n: np.ndarray, Xdot: np.ndarray, normal_force: float, friction: float, slip_velocity: float
) -> np.ndarray:
    """Regularised Coulomb friction that the tool exerts on a wall, along its sliding velocity:

        F_t = μ f_n v_t / √(|v_t|² + v_s²),   v_t = (I − n nᵀ) Ẋ

    with f_n ≥ 0 the normal force [N] and n the wall's unit normal. |F_t| → μ f_n once
    |v_t| ≫ v_s; the robot feels −F_t, against its motion, so friction only dissipates.
    """
    v_t = Xdot - ops.dot(n, Xdot) * n
    return (friction * normal_force / ops.sqrt(ops.dot(v_t, v_t) + slip_velocity**2)) * v_t


def wall_force(
    depth: float, magnitude: float, n: np.ndarray, Xdot: np.ndarray, friction: float, slip_velocity: float
) -> np.ndarray:
    """What a spring-damper wall with unit normal n (p,) out of the solid feels from the tool:

        F = −n f + F_t   while penetrated (δ > 0) and pushed (f > 0),   F = 0 otherwise,

    with f = ``magnitude`` the normal force [N] and F_t the friction of :func:`friction_force`.
    On numbers the zero of a free tool, or of a frictionless wall's F_t, is not computed."""
    touching = ops.logical_and(depth > 0.0, magnitude > 0.0)
    if not ops.is_symbolic(touching):
        if not touching:
            return ops.zeros_like(n)
        if not ops.is_symbolic(friction) and friction == 0.0:
            return (-magnitude) * n
    F = (-magnitude) * n + friction_force(n, Xdot, magnitude, friction, slip_velocity)
    return ops.where(touching, F, ops.zeros_like(F))
