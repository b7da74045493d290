"""What the walls share: the checks of a surface's coefficients, and regularised Coulomb friction."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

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
    v_t = Xdot - float(n @ Xdot) * n
    return (friction * normal_force / math.sqrt(float(v_t @ v_t) + slip_velocity**2)) * v_t
