"""Robot model: a thin wrapper over a Pinocchio model and data.

The wrapper loads a URDF, picks an end-effector frame and the task axes, and
answers the questions of model (1) and kinematics (2)-(3) from one kinematics
pass per evaluation (:meth:`Robot.update`):

    X = h(q)          (2)   task position,  shape (p,)   [m]
    Ẋ = J(q) q̇        (3)   task velocity,  shape (p,)   [m/s]
    J                       task Jacobian,  shape (p, n) [m/rad]
    G(q)                    gravity torque, shape (n,)   [N·m]

and forward dynamics of (1), q̈ = M⁻¹ (U − Jᵀ F − H − G), by Pinocchio's ABA.

A pose task adds rotation rows (``rotation_axes``, r ≤ 3 of them): the tool's
orientation R and the world-aligned angular rows of the frame Jacobian, ω = J_ω q̇
(:class:`Pose`), so that the task has p + r rows (:mod:`pinforce.control.task`).
X, Ẋ and J stay the position rows: the environment acts on them only.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from pinforce.errors import FrameNotFound, PinforceError
from pinforce.robot.axes import AXIS_INDEX, check_axes, row_slice
from pinforce.robot.build import build_model
from pinforce.robot.sources import RobotSource, find_package_dirs
from pinforce.robot.urdf import read_urdf

_new = tuple.__new__  # a NamedTuple from a tuple, without the Python-level __new__ (half the cost)
LOCAL_WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
# the Pinocchio calls of the hot path, bound once (a module attribute costs a lookup per call)
_frame_jacobian, _frame_placement = pin.computeFrameJacobian, pin.updateFramePlacement
_gravity, _aba, _kinetic_energy = pin.computeGeneralizedGravity, pin.aba, pin.computeKineticEnergy


class Pose(NamedTuple):
    """The rotation rows of a pose task at one state (world-aligned frame at the tool)."""

    R: np.ndarray  # (3, 3) the tool's orientation, world ← tool
    omega: np.ndarray  # (r,) [rad/s] the task's rows of the tool's angular velocity ω
    J_task: np.ndarray  # (p + r, n) the position rows J, then the rotation rows J_ω
    rows: slice | np.ndarray  # which of ω's three world axes the task has


class KinematicState(NamedTuple):
    """What one kinematics pass yields at (q, q̇); arrays belong to the caller after return.

    X, Ẋ and J are the task's position rows; ``pose`` has its rotation rows, or is None
    for a position task."""

    q: np.ndarray  # (n,) [rad]
    v: np.ndarray  # (n,) [rad/s]
    X: np.ndarray  # (p,) [m]
    Xdot: np.ndarray  # (p,) [m/s]
    J: np.ndarray  # (p, n) [m/rad]
    G: np.ndarray  # (n,) [N·m]
    pose: Pose | None = None

    def copy(self) -> KinematicState:
        """A copy whose arrays are its own."""
        pose = self.pose
        if pose is not None:
            pose = Pose(pose.R.copy(), pose.omega.copy(), pose.J_task.copy(), pose.rows)
        q, v, X, Xdot, J, G = (np.array(a, copy=True) for a in self[:6])
        return KinematicState(q, v, X, Xdot, J, G, pose)


class Robot:
    """A URDF arm in Pinocchio with an end-effector frame and task axes.

    Args:
        model: Pinocchio model (kept, never modified).
        end_effector: name of the frame whose position is the task X.
        task_axes: world axes spanned by the task space, e.g. ``"xz"`` for a
            planar arm in the x-z plane (p = 2) or ``"xyz"`` (p = 3).
        name: a label for summaries.
        source: the files the model was built from (URDF, mesh package dirs), if known.
        rotation_axes: world axes of the tool's rotation the task holds too: ``"xyz"`` for
            the whole pose, ``""`` (default) for a position task.
    """

    def __init__(
        self,
        model: pin.Model,
        end_effector: str,
        task_axes: str = "xyz",
        name: str = "",
        source: RobotSource | None = None,
        rotation_axes: str = "",
    ) -> None:
        if not model.existFrame(end_effector):
            raise FrameNotFound(end_effector, [f.name for f in model.frames])
        check_axes("task axes", task_axes, "'xz'")
        if rotation_axes:
            check_axes("rotation axes", rotation_axes, "'xyz'")
            if len(task_axes) != 3:
                raise PinforceError(
                    f"a pose task (rotation axes '{rotation_axes}') needs the whole position, task_axes "
                    f"'xyz'; got '{task_axes}'"
                )
        self.model = model
        self.data = model.createData()
        self.name = name or model.name
        self.end_effector = end_effector
        self.frame_id = model.getFrameId(end_effector)
        self.task_axes = task_axes
        self.axes = np.array([AXIS_INDEX[a] for a in task_axes])
        self._rows = row_slice(self.axes)
        self._strided = not (isinstance(self._rows, slice) and self._rows.step == 1)  # J rows to copy
        self._some_rows = self.task_axes != "xyz"  # X is the translation's rows, not all of it
        self.source = source
        self.rotation_axes = rotation_axes
        rotation = np.array([AXIS_INDEX[a] for a in rotation_axes], dtype=int)
        self.rotation_rows = row_slice(rotation) if rotation_axes else rotation
        self.task_rows = np.concatenate((self.axes, 3 + rotation))
        if rotation_axes:
            self.update = self._update_pose  # type: ignore[method-assign]

    def with_rotation(self, rotation_axes: str) -> Robot:
        """The same arm, model and source with the rotation rows ``rotation_axes`` in its task
        (its own data)."""
        return Robot(self.model, self.end_effector, self.task_axes, self.name, self.source, rotation_axes)

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        end_effector: str,
        task_axes: str = "xyz",
        package_dirs: tuple[str, ...] | list[str] = (),
        locked_joints: Sequence[tuple[str, float]] = (),
    ) -> Robot:
        """Load a URDF file, read once and checked first so a bad file gets a clear error.

        ``package_dirs`` are searched first for ``package://`` meshes; the folders
        above the URDF are searched next (:func:`pinforce.sources.find_package_dirs`).
        ``locked_joints`` (name, value [rad or m]) are fixed at their values and leave the model
        (a gripper, as the catalogue locks the Panda's fingers).
        """
        path = Path(path)
        text = read_urdf(path)
        source = RobotSource(
            str(path.resolve()),
            find_package_dirs(path, package_dirs, text),
            locked_joints=tuple(locked_joints),
        )
        model = build_model(source, text)
        return cls(model, end_effector, task_axes, name=model.name, source=source)

    @classmethod
    def from_source(cls, source: RobotSource, end_effector: str, task_axes: str = "xyz") -> Robot:
        """The arm of a source's file: its URDF, or its MuJoCo scene (:mod:`pinforce.robot.mjcf`)."""
        return cls(build_model(source), end_effector, task_axes, source=source)

    @classmethod
    def from_urdf_text(
        cls,
        text: str,
        end_effector: str,
        task_axes: str = "xyz",
        label: str = "<text>",
        locked_joints: Sequence[tuple[str, float]] = (),
    ) -> Robot:
        """The same from a URDF's text, with no file and no meshes (a sweep's task on another machine);
        ``label`` names it in messages."""
        model = build_model(RobotSource(label, locked_joints=tuple(locked_joints)), text)
        return cls(model, end_effector, task_axes, name=model.name)

    @property
    def n(self) -> int:
        """Number of joint velocities n."""
        return int(self.model.nv)

    @property
    def p(self) -> int:
        """Dimension p of the task's position, the space the environment acts in."""
        return len(self.axes)

    @property
    def r(self) -> int:
        """Number of the task's rotation rows (0 for a position task)."""
        return len(self.rotation_axes)

    @property
    def task_dim(self) -> int:
        """Rows of the whole task, p + r: the dimension of the controller's gains."""
        return len(self.axes) + len(self.rotation_axes)

    @property
    def pose_rows(self) -> np.ndarray:
        """The rows of a pose error [position; rotation] (6,) that pose inverse kinematics solves for:
        a pose task's rows, all six for a position task."""
        return self.task_rows if self.rotation_axes else np.arange(6)

    @property
    def effort_limit(self) -> np.ndarray:
        """Joint effort limits from the URDF, shape (n,) [N·m]."""
        return np.array(self.model.effortLimit, dtype=float)

    @property
    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint position limits from the URDF, (lower, upper), each (nq,) [rad or m].

        Only one-coordinate joints (revolute, prismatic) whose URDF gives lower < upper
        have limits; every other coordinate gets (−inf, inf).
        """
        model = self.model
        lower, upper = np.full(model.nq, -np.inf), np.full(model.nq, np.inf)
        for joint in model.joints[1:]:
            i = joint.idx_q
            lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
            if joint.nq == 1 and joint.nv == 1 and lo < hi:
                lower[i], upper[i] = lo, hi
        return lower, upper

    def update(self, q: np.ndarray, v: np.ndarray) -> KinematicState:
        """One kinematics pass at (q, q̇): X (2), Ẋ = J q̇ (3), J and G.

        The pass runs along the end effector's chain only (``computeFrameJacobian``);
        G takes a second, gravity-only pass. Task rows are picked by a slice when the
        axes allow it ("xz" is rows 0:3:2), then made contiguous: products with a
        strided view cost twice as much.
        """
        model, data, frame, rows = self.model, self.data, self.frame_id, self._rows
        J = _frame_jacobian(model, data, q, frame, LOCAL_WORLD_ALIGNED)[rows]
        if self._strided:
            J = J.copy()  # C-contiguous; a third of np.ascontiguousarray's cost
        X = _frame_placement(model, data, frame).translation  # a view of a new array
        if self._some_rows:
            X = X[rows]
        G = _gravity(model, data, q)  # a new array (checked in tests/test_robot.py)
        return _new(KinematicState, (q, v, X, J.dot(v), J, G, None))

    def _update_pose(self, q: np.ndarray, v: np.ndarray) -> KinematicState:
        """:meth:`update` of a pose task: one frame Jacobian gives the position rows and the
        rotation rows, J_task = J₆[rows] (p + r, n), and J_task q̇ = [Ẋ; ω]."""
        model, data, frame, p = self.model, self.data, self.frame_id, len(self.axes)
        J = _frame_jacobian(model, data, q, frame, LOCAL_WORLD_ALIGNED)[self.task_rows]
        placement = _frame_placement(model, data, frame)
        G = _gravity(model, data, q)
        velocity = J.dot(v)
        pose = _new(Pose, (placement.rotation, velocity[p:], J, self.rotation_rows))
        return _new(KinematicState, (q, v, placement.translation[self._rows], velocity[:p], J[:p], G, pose))

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Model (1) solved for q̈ by ABA: q̈ = M⁻¹ (tau − H − G), tau = U − Jᵀ F; (n,) [rad/s²].

        The array is new (Pinocchio returns by value; checked in tests/test_robot.py).
        """
        return _aba(self.model, self.data, q, v, tau)

    def position(self, q: np.ndarray) -> np.ndarray:
        """Task position X = h(q) (2), shape (p,) [m]."""
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, self.frame_id).translation[self.axes].copy()

    def orientation(self, q: np.ndarray) -> np.ndarray:
        """The end-effector frame's orientation R (3, 3), world ← tool."""
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, self.frame_id).rotation.copy()

    def orientations(self, q: np.ndarray) -> np.ndarray:
        """R at each of N configurations q (N, nq): (N, 3, 3), world ← tool; in data of its own, so the
        robot's data keep what the last evaluation left."""
        model, data, frame = self.model, self.model.createData(), self.frame_id
        out = np.empty((len(q), 3, 3))
        for k, qk in enumerate(q):
            pin.framesForwardKinematics(model, data, qk)
            out[k] = data.oMf[frame].rotation
        return out

    def pose_error(self, q: np.ndarray, position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
        """e = [p_d − p; log(R_d Rᵀ)] (6,) [m, rad] of the end-effector frame at q, world-aligned;
        ``position`` (3,) [m], ``rotation`` (3, 3)."""
        pin.forwardKinematics(self.model, self.data, q)
        placement = pin.updateFramePlacement(self.model, self.data, self.frame_id)
        return np.concatenate((position - placement.translation, pin.log3(rotation @ placement.rotation.T)))

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Task Jacobian J(q), shape (p, n) [m/rad]."""
        return pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, pin.LOCAL_WORLD_ALIGNED)[
            self.axes
        ].copy()

    def task_jacobian(self, q: np.ndarray) -> np.ndarray:
        """The whole task's Jacobian (p + r, n): the position rows, then a pose task's rotation rows."""
        J = pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, LOCAL_WORLD_ALIGNED)
        return np.ascontiguousarray(J[self.task_rows])

    def solve_mass(self, q: np.ndarray, B: np.ndarray) -> np.ndarray:
        """M(q)⁻¹ B (n, k) [rad/s² per N·m] for B (n, k)."""
        return np.linalg.solve(self.mass_matrix(q), B)

    def integrate(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """q ⊕ v (nq,): the configuration that q̇ = v reaches from q in unit time (``pin.integrate``)."""
        return pin.integrate(self.model, q, v)

    def difference(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """q1 ⊖ q0 (n,) [rad]: the velocity that takes q0 to q1 in unit time (``pin.difference``)."""
        return pin.difference(self.model, q0, q1)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia M(q) by CRBA, symmetric, shape (n, n) [kg·m²]."""
        M = pin.crba(self.model, self.data, q)
        return np.triu(M) + np.triu(M, 1).T

    def nonlinear_effects(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """H(q, q̇) + G(q) of model (1) by RNEA with q̈ = 0, shape (n,) [N·m]."""
        return pin.nonLinearEffects(self.model, self.data, q, v).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q), shape (n,) [N·m]."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def kinetic_energy(self, q: np.ndarray, v: np.ndarray) -> float:
        """T = ½ q̇ᵀ M q̇ [J]."""
        return float(pin.computeKineticEnergy(self.model, self.data, q, v))

    def last_kinetic_energy(self) -> float:
        """T = ½ q̇ᵀ M q̇ [J] at the (q, q̇) of the last :meth:`forward_dynamics` call: ABA leaves
        each body's velocity in the data, so this is a sum over the bodies, no kinematics pass."""
        return _kinetic_energy(self.model, self.data)  # a float already

    def potential_energy(self, q: np.ndarray) -> float:
        """Gravitational potential energy [J], zero at the world origin height."""
        return float(pin.computePotentialEnergy(self.model, self.data, q))
