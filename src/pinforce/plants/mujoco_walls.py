"""The environments as MuJoCo geometry, each built from its own keys into a :class:`Scene`.

Geometry per environment type (task coordinates to world: the task axes, the other world axes at
the tool's position at the start):

- the plane wall (:class:`PlaneWall`): one box plate on one slide along −n (:func:`plane_geometry`);
- the circular wall (:class:`CircularWall`): a plate turned to face the tool before each step, on a
  radial slide of stiffness u(α)ᵀ(Ke + ΔKe)u(α) at its angle α (:func:`ring_geometry`);
- free space: nothing;
- any other environment through its own hook, a method ``mujoco_geometry(scene)`` that calls
  :meth:`Scene.mount` and :meth:`Scene.contact_geom` (``examples/plugins/ball.py``: a sphere);
- an environment with no geometry and no hook (force model (7)) is refused in one line.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from pinforce.plants.mujoco_scene import PLATE_HALF, TOUCHING, Follower, Mount, MuJoCoModelError, Scene
from pinforce.world.environments.base import Environment
from pinforce.world.environments.circular_wall import CircularWall
from pinforce.world.environments.plane_wall import PlaneWall


def plane_geometry(env: PlaneWall, scene: Scene) -> None:
    """One plate, its face the plane moved r into the solid, on a slide into the solid; it starts
    at s = max(0, r − nᵀ(X − P')), where the tool at X just touches its face P'."""
    n = env.unit_normal
    mount = scene.mount(env.point, [-n], [env.normal_stiffness], env.damping)
    nw = scene.world_direction(n)
    face = scene.world_point(env.point) - scene.tool_radius * nw
    scene.box_plate(face, nw, (PLATE_HALF, PLATE_HALF), mount)
    mount.touch = lambda X: np.array([max(0.0, scene.tool_radius - float(nw @ (X - face)) - TOUCHING)])


def ring_geometry(env: CircularWall, scene: Scene) -> None:
    """The circular wall as a plate that turns with the tool: a pivot at the centre c, turned to the
    tool's angle α before every step (a MuJoCo mocap body: moved, never dynamic, so its turning
    gives the plate no velocity), carries on a radial slide a flat plate whose face lies at R + r;
    the slide's spring is the wall's at the tool, kₙ(α) = u(α)ᵀ(Ke + ΔKe)u(α) (set every step), its
    damper b. While the tool presses, the plate is at s = δ and f = kₙ δ + b δ̇, :class:`CircularWall`'s
    force; friction acts on the tool's sliding over a plate that is still within each step.

    Measured alternatives (docs/plants.md): a plate per segment on its own radial slide fails, the
    tool presses deeper (5 cm in the paper) than a segment is wide and meets the next plate's side;
    a rigid ring of flat plates on a hub sprung in the plane bounces the tool off each kink of 2π/N
    (max |ΔF| 1.4 N at N = 360, 4.4 N at 720), and with friction the tool drags the ring sideways;
    a plate turned by a servo chatters in stick-slip with the servo's compliance."""
    import mujoco

    if scene.robot.p != 2:
        raise MuJoCoModelError("the circular wall is a wall of a 2-D task space")
    axis = np.cross(*scene.task)  # the circle's axis, out of the task plane
    face = env.radius + scene.tool_radius
    centre = scene.world_point(env.center)
    u0, e2 = scene.world_direction([1.0, 0.0]), scene.world_direction([0.0, 1.0])
    n = len(scene.mounts)
    pivot = scene.spec.worldbody.add_body(name=f"pinforce_env{n}", pos=centre, mocap=True)
    slide = f"pinforce_env{n}_slide0"
    plate = pivot.add_body(name=f"pinforce_env{n}_plate")
    plate.mass, plate.ipos, plate.explicitinertial, plate.gravcomp = scene.plate_mass, face * u0, True, 1.0
    plate.inertia = [scene.plate_mass * 1e-4] * 3
    S = env.stiffness
    if scene.contact == "plate":
        damper = [env.damping, 0.0, 0.0]
        plate.add_joint(name=slide, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=u0, damping=damper)
        mount = Mount(plate, np.array([u0]), np.array([1.0]), env.damping, [slide], pivot=pivot.name)
    else:  # the plate fixed on the pivot, MuJoCo's direct stiffness the mean of Ke + ΔKe's eigenvalues
        slide = ""
        k = np.array([float(np.trace(S)) / 2.0])
        mount = Mount(plate, np.zeros((0, 3)), k, env.damping, pivot=pivot.name)
    scene.mounts.append(mount)
    scene.box_plate(centre + face * u0, -u0, (PLATE_HALF, 0.1), mount, axis, centre)
    scene.followers.append(Follower(pivot.name, slide, u0, e2, axis, lambda a: _normal_stiffness(S, a)))

    def touch(X: np.ndarray) -> np.ndarray:  # the plate pressed in by δ
        d = (X - centre) @ scene.task.T
        return np.array([max(float(np.linalg.norm(d)) - env.radius - TOUCHING, 0.0)])

    mount.touch = touch


def _normal_stiffness(S: np.ndarray, angle: float) -> float:
    """kₙ = uᵀ S u [N/m] along the task-plane direction u = (cos α, sin α)."""
    u = np.array([math.cos(angle), math.sin(angle)])
    return float(u @ S @ u)


def _free_space(env: Environment, scene: Scene) -> None:
    """Free space: nothing to touch."""


BUILT_IN: dict[str, Callable[[Any, Scene], None]] = {  # the shipped environments, by registered name
    "plane": plane_geometry,
    "wall": ring_geometry,
    "none": _free_space,
}


def build_geometry(env: Environment, scene: Scene) -> None:
    """The environment's geometry in ``scene``: its type's own hook ``mujoco_geometry(scene)``, else
    a shipped type's (:data:`BUILT_IN`); :class:`MuJoCoModelError` for an environment with neither."""
    hook: Callable[[Scene], None] | None = getattr(env, "mujoco_geometry", None)
    if hook is not None:
        hook(scene)
    elif env.type_name in BUILT_IN:
        BUILT_IN[env.type_name](env, scene)
    else:
        raise MuJoCoModelError(
            f"environment '{env.type_name or type(env).__name__}' ({env.title}) has no geometry for the "
            "MuJoCo plant: use a wall (plane, wall) or give the type a mujoco_geometry(scene) method "
            "(see examples/plugins/ball.py)"
        )
