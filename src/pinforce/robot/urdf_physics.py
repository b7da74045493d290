"""What no real arm has, in a URDF's links and joints (:mod:`pinforce.robot.urdf_tree`): the physical
checks, made on the XML's numbers, before Pinocchio sees them.

A value outside its range below is refused, naming the link or joint and the range: 1e300 kg or
1e-300 kg·m² are typing errors or generated files gone wrong, and they turn the dynamics into
overflow or a singular mass matrix long after the file was read. The ranges hold every arm of
example-robot-data with room to spare (its lightest link 1e-9 kg, its smallest principal moment
5e-21 kg·m², its largest effort 5e4 N·m, velocity 1e4 rad/s, position limit 1e16, the convention of
some files for "unbounded").
"""

from __future__ import annotations

import math
from collections.abc import Collection

import numpy as np

from pinforce.robot.urdf_tree import Joint, Link, Tree

MASS = (1e-12, 1e6)  # [kg] a link's mass, or 0 with a zero inertia (a massless frame)
MOMENT = (1e-30, 1e6)  # [kg·m²] a principal moment of inertia
LENGTH = 1e3  # [m] the largest offset of an <origin>
ANGLE = 1e4  # [rad] the largest angle of an <origin>'s rpy
POSITION = (1e-12, 1e16)  # [rad or m] a position limit's magnitude, or 0
EFFORT = (1e-6, 1e7)  # [N·m or N] an effort limit, or 0 (none given)
VELOCITY = (1e-6, 1e5)  # [rad/s or m/s] a velocity limit, or 0 (none given)


def _outside(value: float, bounds: tuple[float, float], zero: bool = True) -> bool:
    """Whether |value| is neither in [low, high] nor (if ``zero``) 0."""
    return not ((zero and value == 0.0) or bounds[0] <= abs(value) <= bounds[1])


def check_physics(tree: Tree, locked: Collection[str] = ()) -> str:
    """What no real arm has in ``tree``, or "" if nothing.

    Every <inertial>: a mass in :data:`MASS` and an inertia that is symmetric positive definite with
    principal moments in :data:`MOMENT` meeting the triangle inequalities (I₁ + I₂ ≥ I₃); links
    without one, or with mass and inertia written as zeros (tool frames of published arms), stay
    massless. Every <origin> within :data:`LENGTH` and :data:`ANGLE`. Every joint: no <mimic> unless
    the joint is ``locked`` (pinforce simulates every joint it keeps as actuated); unless fixed, a
    finite non-zero axis, a <limit> with effort and velocity where URDF needs one, lower ≤ upper,
    and limits, efforts and velocities in :data:`POSITION`, :data:`EFFORT`, :data:`VELOCITY` (or 0).
    """
    for link in tree.links:
        problem = _link_problem(link)
        if problem:
            return problem
    for joint in tree.joints:
        problem = _joint_problem(joint, joint.name in locked)
        if problem:
            return problem
    return ""


def _origin_problem(origin: np.ndarray, where: str) -> str:
    if not np.all(np.isfinite(origin)):
        return f"{where} has a non-finite origin"
    if np.abs(origin[:3]).max() > LENGTH or np.abs(origin[3:]).max() > ANGLE:
        return (
            f"{where} has origin xyz {origin[:3].tolist()} m, rpy {origin[3:].tolist()} rad, which no arm "
            f"has; give offsets within {LENGTH:g} m and angles within {ANGLE:g} rad"
        )
    return ""


def _link_problem(link: Link) -> str:
    inertial = link.inertial
    if inertial is None:
        return ""
    mass, inertia = inertial.mass, inertial.inertia
    if not (math.isfinite(mass) and np.all(np.isfinite(inertia)) and np.all(np.isfinite(inertial.origin))):
        return f"link '{link.name}' has a non-finite mass, inertia or inertial origin"
    problem = _origin_problem(inertial.origin, f"the <inertial> of link '{link.name}'")
    if problem:
        return problem
    if mass == 0.0 and not inertia.any():
        return ""  # a massless link written out (a tool frame, say), as published arms do
    if not mass > 0.0:
        return f"link '{link.name}' has mass {mass} kg; a link with mass needs a mass > 0"
    if _outside(mass, MASS, zero=False):
        return (
            f"link '{link.name}' has mass {mass:g} kg, which no arm's link has; give a mass in "
            f"[{MASS[0]:g}, {MASS[1]:g}] kg"
        )
    moments = np.linalg.eigvalsh(inertia)
    if not moments.min() > 0.0:
        return (
            f"link '{link.name}' has an inertia that is not positive definite (principal moments "
            f"{np.round(moments, 9).tolist()} kg·m²)"
        )
    if _outside(moments.min(), MOMENT, zero=False) or _outside(moments.max(), MOMENT, zero=False):
        return (
            f"link '{link.name}' has principal moments of inertia {[float(f'{m:.3g}') for m in moments]} "
            f"kg·m², which no arm's link has; give moments in [{MOMENT[0]:g}, {MOMENT[1]:g}] kg·m²"
        )
    if moments[0] + moments[1] < moments[2] * (1.0 - 1e-6):
        return (
            f"link '{link.name}' has principal moments {np.round(moments, 9).tolist()} kg·m², "
            "which break the triangle inequality I1 + I2 >= I3: no rigid body has them"
        )
    return ""


def _joint_problem(joint: Joint, locked: bool) -> str:
    name = joint.name
    if joint.mimic and not locked:
        return (
            f"joint '{name}' mimics '{joint.mimic}'; pinforce does not simulate mimic joints: lock it "
            "([robot] locked_joints) or remove the <mimic> (the joint is then actuated on its own)"
        )
    problem = _origin_problem(joint.origin, f"joint '{name}'")
    if problem:
        return problem
    if joint.type == "fixed":
        return ""  # its axis and limits, if written, are not read
    axis = joint.axis
    if not (np.all(np.isfinite(axis)) and float(np.linalg.norm(axis)) > 1e-12):
        return f"joint '{name}' has axis {axis.tolist()}; give a finite non-zero axis"
    limit = joint.limit
    if (limit is None and joint.type in ("revolute", "prismatic")) or (
        limit is not None and None in (limit.effort, limit.velocity)
    ):
        return (
            f"joint '{name}' has no <limit> with effort and velocity, which a URDF's {joint.type} joint "
            'needs: add one, e.g. <limit lower="-3.14" upper="3.14" effort="50" velocity="3"/>'
        )
    if limit is None:
        return ""
    values = [v for v in (limit.lower, limit.upper, limit.effort, limit.velocity) if v is not None]
    if not all(math.isfinite(v) for v in values):
        return f"joint '{name}' has a non-finite limit"
    if limit.lower is not None and limit.upper is not None and limit.lower > limit.upper:
        return f"joint '{name}' has lower limit {limit.lower} > upper limit {limit.upper}"
    if (limit.effort or 0.0) < 0.0 or (limit.velocity or 0.0) < 0.0:
        return f"joint '{name}' has a negative effort or velocity limit"
    linear = joint.type == "prismatic"
    units = {
        "position": "m" if linear else "rad",
        "effort": "N" if linear else "N·m",
        "velocity": "m/s" if linear else "rad/s",
    }
    for kind, value, bounds in (
        ("position", limit.lower, POSITION),
        ("position", limit.upper, POSITION),
        ("effort", limit.effort, EFFORT),
        ("velocity", limit.velocity, VELOCITY),
    ):
        if value is not None and _outside(value, bounds):
            return (
                f"joint '{name}' has {kind} limit {value:g} {units[kind]}, which no arm has; "
                f"give 0 or a magnitude in [{bounds[0]:g}, {bounds[1]:g}] {units[kind]}"
            )
    return ""
