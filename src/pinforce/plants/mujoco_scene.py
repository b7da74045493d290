"""The environment as MuJoCo geometry: walls that are springs, built from the environment's own keys.

Contact model ("plate", the default, chosen by measurement: docs/plants.md). A wall is a rigid
plate on slide joints, one per direction it gives way in; each slide carries a spring and a
damper,

    f = k s + b ṡ,     k = nᵀ(Ke + ΔKe)n [N/m],  b the wall's damping [N·s/m],

s [m] the plate's displacement into the solid; the tool touches the plate through a hard contact
(solref = (timeconst, 1), timeconst = 2 dt by default; solimp (0.5, 0.999, 10 µm): the impedance
rises from 0.5 at touch to 0.999 at 10 µm, measured in docs/plants.md, where MuJoCo's default
0.9–0.99 over 1 mm let the paper's contact open for a step 130 times in 3001). The tool sphere (radius r)
touching the plate's face at P − r n puts the plate at s = δ = nᵀ(P − X), the spring wall's
penetration, so that f = kₙ δ + b δ̇, as :class:`~pinforce.world.environments.plane_wall.PlaneWall`
computes it, while the tool presses. The plate's mass m_p (``plate_mass``) is the model's one
addition; its weight is compensated (``gravcomp``).

Contact model "solref", measured against it: the same geoms fixed to the world with
solref = (−k, −b), MuJoCo's direct stiffness and damping. That spring acts on the contact's
*acceleration*, aref = −b v − k r; the force that makes it is the effective mass of the contact
times it (scaled by the impedance d), so it is not k·depth: it changes with the arm's posture.

The geometry of each environment type: :mod:`pinforce.plants.mujoco_walls`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from pinforce.errors import PinforceError
from pinforce.robot.model import Robot

TOOL = "pinforce_tool"  # the name of the tool's contact geom
COLLIDES, TOUCHED = 1, 1  # contype of the tool, conaffinity of the environment's geoms: only they touch


class MuJoCoModelError(PinforceError):
    """The environment cannot be built as MuJoCo geometry (exit 2)."""


SOLIMP = (0.5, 0.999, 1e-5, 0.5, 2.0)  # impedance 0.5 at touch to 0.999 at 10 µm (MuJoCo's: 0.9..0.95, 1 mm)
PLATE_HALF = 2.0  # [m] half the side of a plane wall's plate, and of a ring's out-of-plane depth
THICKNESS = 0.05  # [m] half the thickness of a plate
TOUCHING = SOLIMP[2]  # [m] where a wall starts pressed in, its impedance at the top (contact there)


@dataclass(frozen=True)
class Follower:
    """A plate on a mocap ``pivot`` that the plant turns, before each step, to face the tool:
    α = atan2(wᵀe₂, wᵀe₁), w the tool's offset from the pivot, e₁ the plate's direction at α = 0,
    about ``axis``; its ``slide`` (none, "", in the "solref" model) gets the stiffness
    ``stiffness(α)`` [N/m] at that angle."""

    pivot: str
    slide: str
    e1: np.ndarray
    e2: np.ndarray
    axis: np.ndarray
    stiffness: Callable[[float], float]

    def angle(self, w: np.ndarray) -> float:
        """α [rad] of the tool at world offset w (3,) from the pivot."""
        return math.atan2(float(w @ self.e2), float(w @ self.e1))


@dataclass
class Mount:
    """A body of the environment: on slides (the "plate" model) or fixed (the "solref" model).

    body: the ``MjsBody``; axes (k, 3) the world directions of its slides (none when fixed);
    stiffness (k,) [N/m] and damping b [N·s/m] of each slide; the "solref" model gives its geoms
    solref = (−mean stiffness, −b)."""

    body: Any
    axes: np.ndarray
    stiffness: np.ndarray
    damping: float
    joints: list[str] = field(default_factory=list)
    touch: Callable[[np.ndarray], np.ndarray] | None = None  # tool centre (3,) -> slide positions (k,)
    pivot: str = ""  # the body it hangs from, below the world, if not its own (a turned plate's)

    @property
    def root(self) -> str:
        """The name of the world's child that carries it (what the arm's check leaves out)."""
        return self.pivot or str(self.body.name)


class Scene:
    """Builds the environment's geometry into a ``mujoco.MjSpec`` that already holds the arm.

    Args:
        spec: the model being built. robot: the law's arm (task axes). q0 (nq,) [rad]: the start.
        friction: μ of the environment's surface (0: frictionless, condim 1; else condim 3).
        tool_radius: r [m] of the tool sphere. contact: "plate" or "solref".
        plate_mass: m_p [kg] of each plate. timeconst: [s] of the hard contact (solref).
    """

    def __init__(
        self,
        spec: Any,
        robot: Robot,
        q0: np.ndarray,
        *,
        friction: float,
        tool_radius: float,
        contact: str,
        plate_mass: float,
        timeconst: float,
    ) -> None:
        self.spec, self.robot = spec, robot
        self.friction, self.tool_radius = float(friction), float(tool_radius)
        self.contact, self.plate_mass, self.timeconst = contact, float(plate_mass), float(timeconst)
        self.mounts: list[Mount] = []
        self.followers: list[Follower] = []
        self.origin = _tool_position(robot, q0)
        self.task = np.eye(3)[robot.axes]  # (p, 3): the task axes as world directions

    def world_point(self, X: ArrayLike) -> np.ndarray:
        """A task point X (p,) [m] in the world (3,): the other axes at the tool's start position."""
        out = self.origin.copy()
        out[self.robot.axes] = np.asarray(X, dtype=float)
        return out

    def world_direction(self, d: ArrayLike) -> np.ndarray:
        """A task direction d (p,) as a unit world vector (3,)."""
        w = np.asarray(d, dtype=float) @ self.task
        return w / np.linalg.norm(w)

    def mount(
        self,
        X: ArrayLike,
        directions: ArrayLike,
        stiffness: ArrayLike,
        damping: float,
    ) -> Mount:
        """A body at task point X (p,) [m] that gives way along each task direction (k, p), with a
        spring of ``stiffness`` (k,) [N/m] and a damper ``damping`` [N·s/m] on each (the "plate"
        model); fixed to the world in the "solref" model. Its geoms come from :meth:`contact_geom`."""
        import mujoco

        body = self.spec.worldbody.add_body(name=f"pinforce_env{len(self.mounts)}", pos=self.world_point(X))
        axes = np.array([self.world_direction(d) for d in np.atleast_2d(np.asarray(directions, dtype=float))])
        k = np.asarray(stiffness, dtype=float)
        mount = Mount(body, axes if self.contact == "plate" else np.zeros((0, 3)), k, float(damping))
        if self.contact == "plate":
            body.mass = self.plate_mass
            body.inertia = [self.plate_mass * 1e-4] * 3
            body.explicitinertial = True
            body.gravcomp = 1.0
            for j, (a, kj) in enumerate(zip(axes, k, strict=True)):
                name = f"pinforce_env{len(self.mounts)}_slide{j}"
                body.add_joint(
                    name=name,
                    type=mujoco.mjtJoint.mjJNT_SLIDE,
                    axis=a,
                    stiffness=[kj, 0.0, 0.0],
                    damping=[float(damping), 0.0, 0.0],
                    springref=0.0,
                )
                mount.joints.append(name)
        self.mounts.append(mount)
        return mount

    def spring_mount(self, X: ArrayLike, stiffness: np.ndarray, damping: float) -> Mount:
        """A body at task point X (p,) [m] held by the spring ``stiffness`` (p, p) [N/m] in the task
        space: slides along its eigenvectors with its eigenvalues as stiffness, ``damping`` on each."""
        S = np.asarray(stiffness, dtype=float)
        k, V = np.linalg.eigh(0.5 * (S + S.T))
        return self.mount(X, V.T, k, damping)

    def contact_geom(self, mount: Mount, **attributes: Any) -> Any:
        """A geom of ``mount`` (``MjsBody.add_geom`` attributes: type, size, pos, quat) that the tool
        touches, with the environment's contact parameters; it touches nothing else."""
        geom = mount.body.add_geom(**attributes)
        geom.contype, geom.conaffinity, geom.priority = 0, TOUCHED, 1
        geom.condim = 1 if self.friction == 0.0 else 3
        geom.friction = [self.friction, 0.0, 0.0]
        geom.solimp = list(SOLIMP)
        if self.contact == "plate":
            geom.solref = [self.timeconst, 1.0]
        else:
            geom.solref = [-float(mount.stiffness.mean()), -mount.damping]
        return geom

    def box_plate(
        self,
        point: np.ndarray,
        normal: np.ndarray,
        half: tuple[float, float],
        mount: Mount,
        tangent: np.ndarray | None = None,
        origin: np.ndarray | None = None,
    ) -> Any:
        """A box plate of ``mount`` whose face, of half sides ``half`` [m], lies at world ``point``
        with world unit ``normal`` out of the solid (the plate behind it)."""
        import mujoco

        t = tangent if tangent is not None else _perpendicular(normal)
        t = t - (t @ normal) * normal
        t /= np.linalg.norm(t)
        R = np.column_stack((t, np.cross(-normal, t), -normal))  # right-handed, the box's z into the solid
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, R.reshape(-1))
        body = np.asarray(mount.body.pos, dtype=float) if origin is None else origin
        centre = point - THICKNESS * normal - body
        return self.contact_geom(
            mount, type=mujoco.mjtGeom.mjGEOM_BOX, size=[half[0], half[1], THICKNESS], pos=centre, quat=quat
        )


def _tool_position(robot: Robot, q0: np.ndarray) -> np.ndarray:
    """The end-effector frame's world position (3,) [m] at q0."""
    import pinocchio as pin

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q0)
    return np.array(data.oMf[robot.frame_id].translation, dtype=float)


def _perpendicular(n: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to unit n (3,)."""
    e = np.eye(3)[int(np.argmin(np.abs(n)))]
    t = np.cross(n, e)
    return t / np.linalg.norm(t)
