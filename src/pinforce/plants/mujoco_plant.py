"""The MuJoCo plant: the law's torques applied to MuJoCo's model of the arm touching MuJoCo geometry.

The model: the scenario's arm (:mod:`pinforce.plants.mujoco_build`, checked equal to Pinocchio's),
its own geoms colliding with nothing, the tool as a sphere of radius r at the end-effector frame
(the builder's site), and the environment as geometry (:mod:`pinforce.plants.mujoco_walls`).
One control period is ``m = period / dt`` MuJoCo steps (``integrator`` RK4 or implicit-fast, at
the scenario's dt), U held in ``qfrc_applied``.

The measured force is what the tool exerts on the environment, summed over the tool's contacts,
in the world frame (``mj_contactForce`` gives each contact's force in its frame, rows normal,
tangent, tangent; the normal points from geom1 to geom2, and geom1 pushes geom2 along it):

    F_world = Σ_c ± frameᵀ f_c,  + where the tool is geom1, − where it is geom2;   F = F_world[axes]

in task coordinates (p,) [N], recorded as the run's F, as the spring wall's is.

At the start the arm is put at q0 and each plate is moved to where the tool touches it (the tool
may start pressed in, as the paper's reference is): the contacts' penetrations are pushed out
along the plates' slides, so that the walls start at the spring wall's force.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from pinforce.errors import PinforceError
from pinforce.plants.base import LAW, PLANTS, Measurement, Plant, PlantDiverged
from pinforce.plants.mujoco_build import SITE, arm_spec, compile_arm
from pinforce.plants.mujoco_scene import COLLIDES, TOOL, TOUCHING, Scene
from pinforce.plants.mujoco_walls import build_geometry
from pinforce.robot.model import Robot
from pinforce.schema import Key, Params
from pinforce.simulation.simulate import steps_of
from pinforce.world.environments.base import Environment

if TYPE_CHECKING:
    from pinforce.context import PlantContext

INTEGRATORS = ("rk4", "implicitfast")
CONTACTS = ("plate", "solref")


@PLANTS.register("mujoco")
class MuJoCoPlant(Plant):
    """The arm and its environment in MuJoCo; F measured at the tool by ``mj_contactForce``."""

    title = "MuJoCo (its contact solver, the environment as geometry)"
    KEYS = (
        Key(
            "integrator",
            "string",
            "rk4",
            doc="MuJoCo's integrator, at the scenario's dt",
            choices=INTEGRATORS,
        ),
        Key(
            "contact",
            "string",
            "plate",
            doc="plate: walls on springs (k·depth); solref: MuJoCo's direct stiffness (on acceleration)",
            choices=CONTACTS,
        ),
        Key(
            "tool_radius",
            "number",
            0.002,
            "m",
            "radius of the tool's contact sphere",
            minimum=0.0,
            exclusive=True,
            maximum=0.1,
        ),
        Key(
            "plate_mass",
            "number",
            0.01,
            "kg",
            "mass of each wall plate on its springs",
            minimum=0.0,
            exclusive=True,
            maximum=100.0,
        ),
        Key(
            "timeconst",
            "number",
            0.0,
            "s",
            "solref time constant of the hard contact; 0: 2 dt",
            minimum=0.0,
            maximum=1.0,
        ),
        Key("cone", "string", "elliptic", doc="MuJoCo's friction cone", choices=("elliptic", "pyramidal")),
        LAW,
    )

    def __init__(
        self,
        robot: Robot,
        environment: Environment,
        q0: np.ndarray,
        dt: float,
        *,
        integrator: str = "rk4",
        contact: str = "plate",
        tool_radius: float = 0.002,
        plate_mass: float = 0.01,
        timeconst: float = 0.0,
        cone: str = "elliptic",
    ) -> None:
        import mujoco

        if integrator not in INTEGRATORS or contact not in CONTACTS:
            raise PinforceError(f"unknown MuJoCo integrator '{integrator}' or contact model '{contact}'")
        self.robot, self.dt, self.integrator_name, self.contact = robot, float(dt), integrator, contact
        spec = arm_spec(robot)
        for geom in spec.geoms:  # the arm's (and a scene's) own geoms: read, inert
            geom.contype, geom.conaffinity = 0, 0
        site = spec.site(SITE)
        tool = site.parent.add_geom(
            name=TOOL,
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[tool_radius, 0, 0],
            pos=site.pos,
            quat=site.quat,
        )
        tool.contype, tool.conaffinity, tool.condim, tool.friction = COLLIDES, 0, 1, [0.0, 0.0, 0.0]
        scene = Scene(
            spec,
            robot,
            q0,
            friction=float(getattr(environment, "friction", 0.0)),
            tool_radius=tool_radius,
            contact=contact,
            plate_mass=plate_mass,
            timeconst=timeconst or 2.0 * dt,
        )
        build_geometry(environment, scene)
        spec.option.timestep = dt
        spec.option.integrator = {
            "rk4": mujoco.mjtIntegrator.mjINT_RK4,
            "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
        }[integrator]
        spec.option.cone = {
            "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC,
            "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL,
        }[cone]
        moving = [mount.root for mount in scene.mounts if mount.joints or mount.pivot]  # the others: fused
        arm = compile_arm(spec, robot, environment=moving)
        self.model, self.qadr, self.vadr = arm.model, arm.qpos, arm.dof
        self.data = mujoco.MjData(self.model)
        self.tool = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, TOOL)
        self.slides: dict[int, list[tuple[int, np.ndarray]]] = {}  # body id -> (qpos address, world axis)
        self.mounts = scene.mounts
        for mount in scene.mounts:
            b = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, mount.body.name)
            self.slides[b] = [
                (int(self.model.jnt_qposadr[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, j)]), a)
                for j, a in zip(mount.joints, mount.axes, strict=True)
            ]
        self.followers = [  # (mocap index of the pivot, slide joint or -1, follower)
            (
                int(
                    self.model.body_mocapid[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, f.pivot)]
                ),
                mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, f.slide) if f.slide else -1,
                f,
            )
            for f in scene.followers
        ]
        self._force = np.zeros(6)
        self._warnings: list[str] = []
        self._saved_warning: Any = None

    @classmethod
    def from_params(cls, params: Params, context: PlantContext) -> MuJoCoPlant:
        sim = context.simulation
        return cls(
            context.robot,
            context.environment,
            context.q0,
            sim.dt,
            integrator=params.integrator,
            contact=params.contact,
            tool_radius=params.tool_radius,
            plate_mass=params.plate_mass,
            timeconst=params.timeconst,
            cone=params.cone,
        )

    @property
    def integrator(self) -> str:
        return f"mujoco-{self.integrator_name}"

    def describe(self) -> dict[str, Any]:
        return {
            "plant_integrator": self.integrator,
            "plant_contact": self.contact,
            "plant_mujoco_version": __import__("mujoco").__version__,
            "plant_bodies": int(self.model.nbody),
        }

    def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
        import mujoco

        self._saved_warning = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(self._warnings.append)  # MuJoCo's warnings: not to stderr, no log file
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self.qadr] = q0
        d.qvel[self.vadr] = v0
        self._follow()  # the plates turned to the tool, then pressed in
        self._touch()
        mujoco.mj_forward(m, d)
        return self._measure()

    def _touch(self) -> None:
        """Move the plates out of the tool: each penetration pushed out along the plate's slides."""
        import mujoco

        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        tool = d.geom_xpos[self.tool].copy()
        for mount in self.mounts:
            if mount.touch is not None and mount.joints:  # a fixed wall (contact "solref") stays
                b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, mount.body.name)
                s = mount.touch(tool)
                for (adr, _), value in zip(self.slides[b], s, strict=True):
                    d.qpos[adr] = value
        for _ in range(50):  # a mount without touch (a plug-in's hook): push the penetrations out
            mujoco.mj_kinematics(m, d)
            mujoco.mj_collision(m, d)
            deepest = 0.0
            for c in d.contact[: d.ncon]:
                if self.tool not in (c.geom1, c.geom2):
                    continue
                other = c.geom2 if c.geom1 == self.tool else c.geom1
                into = c.frame[:3] * (1.0 if c.geom1 == self.tool else -1.0)  # from the tool into the wall
                if c.dist < -1.5 * TOUCHING and self._untouched(int(m.geom_bodyid[other])):
                    for adr, axis in self.slides.get(int(m.geom_bodyid[other]), []):
                        d.qpos[adr] += -(c.dist + TOUCHING) * float(axis @ into)
                deepest = min(deepest, c.dist)
            if deepest >= -1.5 * TOUCHING:
                return

    def _untouched(self, body: int) -> bool:
        """Whether ``body`` is a mount that has no touch function of its own."""
        return any(
            mount.touch is None and mount.body.name == self.model.body(body).name for mount in self.mounts
        )

    def step(self, U: np.ndarray, period: float) -> Measurement:
        import mujoco

        m, d = self.model, self.data
        d.qfrc_applied[self.vadr] = U
        for _ in range(steps_of(period, self.dt, "control period")):
            self._follow()
            mujoco.mj_step(m, d)
            if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
                raise PlantDiverged("MuJoCo's accelerations became non-finite (it reset its state)")
        return self._measure()

    def _follow(self) -> None:
        """Each follower's pivot turned to the tool's angle α seen from it (a mocap body: the turn
        gives the plate no velocity), and its slide's stiffness set to the wall's at α."""
        import mujoco

        m, d = self.model, self.data
        if self.followers:
            mujoco.mj_kinematics(m, d)  # the tool where it is now, not where the last step began
        for mocap, slide, follower in self.followers:
            alpha = follower.angle(d.geom_xpos[self.tool] - d.mocap_pos[mocap])
            mujoco.mju_axisAngle2Quat(d.mocap_quat[mocap], follower.axis, alpha)
            if slide >= 0:
                m.jnt_stiffness[slide] = follower.stiffness(alpha)

    def contact_force(self) -> np.ndarray:
        """F_world (3,) [N]: what the tool exerts on the environment, summed over its contacts."""
        import mujoco

        m, d, f, total = self.model, self.data, self._force, np.zeros(3)
        for i in range(d.ncon):
            c = d.contact[i]
            if self.tool == c.geom1 or self.tool == c.geom2:
                mujoco.mj_contactForce(m, d, i, f)
                world = c.frame.reshape(3, 3).T @ f[:3]
                total += world if c.geom1 == self.tool else -world
        return total

    def _measure(self) -> Measurement:
        d = self.data
        F = self.contact_force()[self.robot.axes]
        return Measurement(float(d.time), d.qpos[self.qadr].copy(), d.qvel[self.vadr].copy(), F)

    def close(self) -> None:
        import mujoco

        mujoco.set_mju_user_warning(self._saved_warning)
