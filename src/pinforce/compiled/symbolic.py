"""Model (1) and kinematics (2)-(3) on CasADi symbols, built from the Pinocchio model's own parameters.

A recursive pass over the joints of a :class:`~pinforce.robot.model.Robot` (their
placements ``model.jointPlacements``, axes, ``model.inertias`` and armature), in
Featherstone's articulated-body form with Pinocchio's conventions (spatial vectors
[linear; angular], each body in its joint's frame):

    X = h(q) (2), J (3) and the tool's R: the task rows of the frame Jacobian (LOCAL_WORLD_ALIGNED);
    H + G = RNEA(q, q̇, 0), G(q) = RNEA(q, 0, 0), and J̇q̇ (4), the tool's acceleration at q̈ = 0;
    q̈ = ABA(q, q̇, τ) = M⁻¹ (τ − H − G) (1), and T = ½ q̇ᵀ M q̇ = ½ Σᵢ vᵢᵀ Iᵢ vᵢ.

Joints with one degree of freedom (revolute or prismatic, aligned with an axis or
not) are supported; :func:`unsupported` says why another model is not. The
expressions are checked against Pinocchio's at random states (tests/compiled/test_symbolic.py).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from pinforce.robot.model import Robot

ALIGNED = {"X": 0, "Y": 1, "Z": 2}
REVOLUTE, PRISMATIC = "revolute", "prismatic"

Sym = Any  # a CasADi SX expression (CasADi's own annotations do not cover its operators)


class Joint(NamedTuple):
    """A one-degree-of-freedom joint: its kind, unit axis (3,) in its own frame, and parent."""

    kind: str
    axis: np.ndarray
    parent: int


def _joint(joint: object, parent: int) -> Joint | None:
    name = joint.shortname()  # type: ignore[attr-defined]
    kind = {"JointModelR": REVOLUTE, "JointModelP": PRISMATIC}.get(name[:11])
    if kind is not None and name[11:] in ALIGNED:
        return Joint(kind, np.eye(3)[ALIGNED[name[11:]]], parent)
    kinds = {"JointModelRevoluteUnaligned": REVOLUTE, "JointModelPrismaticUnaligned": PRISMATIC}
    if name in kinds:
        return Joint(kinds[name], np.array(joint.extract().axis, dtype=float), parent)  # type: ignore[attr-defined]
    return None


def unsupported(robot: Robot) -> str:
    """Why the robot's model cannot be built on symbols, or "" if it can."""
    model = robot.model
    for i in range(1, model.njoints):
        if _joint(model.joints[i], int(model.parents[i])) is None:
            return f"joint '{model.names[i]}' is a {model.joints[i].shortname()}, not a one-axis joint"
    if model.frames[robot.frame_id].parentJoint == 0:
        return f"the end effector '{robot.end_effector}' is fixed to the world"
    return ""


def _never() -> Joint:
    raise AssertionError("unsupported() found every joint")


def _skew(a: Sym) -> Sym:
    return ca.vertcat(ca.horzcat(0, -a[2], a[1]), ca.horzcat(a[2], 0, -a[0]), ca.horzcat(-a[1], a[0], 0))


def _spatial_inertia(mass: float, lever: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """The 6×6 inertia [linear; angular] about the joint's origin: [[m 1, −m ĉ], [m ĉ, I_c − m ĉ ĉ]]."""
    c = np.array([[0.0, -lever[2], lever[1]], [lever[2], 0.0, -lever[0]], [-lever[1], lever[0], 0.0]])
    return np.block([[mass * np.eye(3), -mass * c], [mass * c, inertia - mass * c @ c]])


class Kinematics(NamedTuple):
    """One kinematics pass at q: each joint's placement in its parent (R, p) and in the world."""

    local: list[tuple[Sym, Sym]]
    world: list[tuple[Sym, Sym]]


class SymbolicRobot:
    """The robot's kinematics and dynamics as CasADi SX expressions (see the module)."""

    def __init__(self, robot: Robot) -> None:
        reason = unsupported(robot)
        if reason:
            raise ValueError(reason)
        model = robot.model
        self.n, self.axes = robot.n, robot.axes
        self.joints = [
            _joint(model.joints[i], int(model.parents[i])) or _never() for i in range(1, model.njoints)
        ]
        self.placements = [
            (np.array(M.rotation), np.array(M.translation)) for M in list(model.jointPlacements)[1:]
        ]
        self.inertias = [
            _spatial_inertia(I.mass, np.array(I.lever), np.array(I.inertia)) for I in list(model.inertias)[1:]
        ]
        self.armature = np.array(model.armature, dtype=float)
        self.gravity = np.array(model.gravity.linear, dtype=float)
        frame = model.frames[robot.frame_id]
        self.frame_joint = int(frame.parentJoint)
        self.frame_placement = np.array(frame.placement.translation, dtype=float)
        self.frame_rotation = np.array(frame.placement.rotation, dtype=float)
        self.rotation_rows = [int(a) for a in np.arange(3)[robot.rotation_rows]] if robot.r else []

    def _motion(self, joint: Joint, qi: Sym) -> tuple[Sym, Sym]:
        """The joint's own placement (R, p) at qi: Rodrigues' rotation about its axis, or a slide."""
        if joint.kind == PRISMATIC:
            return ca.SX.eye(3), ca.SX(joint.axis) * qi
        c, s, a = ca.cos(qi), ca.sin(qi), joint.axis
        aa = np.outer(a, a)
        if np.count_nonzero(a) == 1:  # along a coordinate axis: that row and column of R are exact
            R = c * ca.DM(np.eye(3) - aa) + ca.DM(aa) + s * _skew(ca.DM(a))
        else:  # Rodrigues: R = c I + s â + (1 − c) a aᵀ
            R = c * ca.SX.eye(3) + s * _skew(ca.DM(a)) + (1.0 - c) * ca.DM(aa)
        return R, ca.SX.zeros(3)

    def kinematics(self, q: Sym) -> Kinematics:
        local, world = [], []
        for i, joint in enumerate(self.joints):
            R0, p0 = self.placements[i]
            Rj, pj = self._motion(joint, q[i])
            R, p = ca.DM(R0) @ Rj, ca.DM(p0) + ca.DM(R0) @ pj
            local.append((R, p))
            if joint.parent == 0:
                world.append((R, p))
            else:
                Rp, pp = world[joint.parent - 1]
                world.append((Rp @ R, pp + Rp @ p))
        return Kinematics(local, world)

    def _subspace(self, i: int) -> Sym:
        joint = self.joints[i]
        zero = np.zeros(3)
        return ca.DM(np.concatenate((joint.axis, zero) if joint.kind == PRISMATIC else (zero, joint.axis)))

    def task(self, kin: Kinematics) -> tuple[Sym, Sym]:
        """X (p,) [m] of the end-effector frame, and J (p, n) [m/rad], its translation Jacobian
        in the world's axes (:meth:`frame`'s rows)."""
        position, J, _ = self.frame(kin)
        rows = [int(a) for a in self.axes]
        return position[rows], J[rows, :]

    def frame(self, kin: Kinematics) -> tuple[Sym, Sym, Sym]:
        """The end-effector frame's position (3,) [m], its Jacobian (6, n) in the world's axes at the
        frame (LOCAL_WORLD_ALIGNED: column j is [R_j a_j × (X − p_j); R_j a_j] (revolute) or
        [R_j a_j; 0] (prismatic) for the joints j that carry the frame, 0 for the others), and its
        rotation R (3, 3), world ← tool."""
        R, p = kin.world[self.frame_joint - 1]
        position = p + R @ ca.DM(self.frame_placement)
        chain, j = set(), self.frame_joint
        while j > 0:
            chain.add(j - 1)
            j = self.joints[j - 1].parent
        columns = []
        for i, joint in enumerate(self.joints):
            if i not in chain:
                columns.append(ca.SX.zeros(6))
                continue
            Ri, pi = kin.world[i]
            axis = Ri @ ca.DM(joint.axis)
            if joint.kind == PRISMATIC:
                columns.append(ca.vertcat(axis, ca.SX.zeros(3)))
            else:
                columns.append(ca.vertcat(ca.cross(axis, position - pi), axis))
        return position, ca.horzcat(*columns), R @ ca.DM(self.frame_rotation)

    def bias_acceleration(self, kin: Kinematics, v: Sym) -> Sym:
        """J̇ q̇ (p + r,) [m/s², rad/s²] of (4), the tool point's acceleration at q̈ = 0 in the world's
        axes, R (a + ω̇ × r + ω × (v + ω × r)) (r its offset in its joint's frame), then R ω̇'s rows."""
        vel, acc = self._velocities(kin, v, ca.SX.zeros(6))
        i = self.frame_joint - 1
        r = ca.DM(self.frame_placement)
        w, w_dot = vel[i][3:], acc[i][3:]
        classical = acc[i][:3] + ca.cross(w_dot, r) + ca.cross(w, vel[i][:3] + ca.cross(w, r))
        R, _ = kin.world[i]
        linear = (R @ classical)[[int(a) for a in self.axes]]
        return ca.vertcat(linear, (R @ w_dot)[self.rotation_rows]) if self.rotation_rows else linear

    def _act_inv(self, R: Sym, p: Sym, m: Sym) -> Sym:
        """A motion m [linear; angular] of the parent in the child's frame: (Rᵀ(v − p × ω), Rᵀ ω)."""
        v, w = m[:3], m[3:]
        return ca.vertcat(R.T @ (v - ca.cross(p, w)), R.T @ w)

    def _act_force(self, R: Sym, p: Sym, f: Sym) -> Sym:
        """A force f [linear; angular] of the child in the parent's frame: (R f, p × R f + R n)."""
        lin = R @ f[:3]
        return ca.vertcat(lin, ca.cross(p, lin) + R @ f[3:])

    @staticmethod
    def _cross_motion(v: Sym, m: Sym) -> Sym:
        return ca.vertcat(ca.cross(v[3:], m[:3]) + ca.cross(v[:3], m[3:]), ca.cross(v[3:], m[3:]))

    @staticmethod
    def _cross_force(v: Sym, f: Sym) -> Sym:
        return ca.vertcat(ca.cross(v[3:], f[:3]), ca.cross(v[3:], f[3:]) + ca.cross(v[:3], f[:3]))

    def _base_acceleration(self) -> Sym:
        return ca.SX(np.concatenate((-self.gravity, np.zeros(3))))  # gravity as a base acceleration

    def gravity_torque(self, kin: Kinematics) -> Sym:
        """G(q) (n,) [N·m] by RNEA with q̇ = q̈ = 0 (its velocity terms are zeros CasADi drops)."""
        return self.nonlinear_effects(kin, ca.SX.zeros(self.n))

    def _velocities(self, kin: Kinematics, v: Sym, base: Sym) -> tuple[list[Sym], list[Sym]]:
        """Each body's vᵢ = X vₚ + S q̇ᵢ and aᵢ = X aₚ + vᵢ × S q̇ᵢ at q̈ = 0, the base's a = ``base``."""
        vel: list[Sym] = []
        acc: list[Sym] = []
        for i, joint in enumerate(self.joints):
            R, p = kin.local[i]
            vJ = self._subspace(i) * v[i]
            vel.append(vJ if joint.parent == 0 else self._act_inv(R, p, vel[joint.parent - 1]) + vJ)
            parent = base if joint.parent == 0 else acc[joint.parent - 1]
            acc.append(self._act_inv(R, p, parent) + self._cross_motion(vel[i], vJ))
        return vel, acc

    def nonlinear_effects(self, kin: Kinematics, v: Sym) -> Sym:
        """H(q, q̇) + G(q) (n,) [N·m] of model (1) by RNEA with q̈ = 0."""
        vel, a = self._velocities(kin, v, self._base_acceleration())
        f = [
            ca.DM(inertia) @ a[i] + self._cross_force(vel[i], ca.DM(inertia) @ vel[i])
            for i, inertia in enumerate(self.inertias)
        ]
        G: list[Sym] = [ca.SX(0)] * self.n
        for i in reversed(range(self.n)):
            G[i] = (self._subspace(i).T @ f[i])[0]
            parent = self.joints[i].parent
            if parent > 0:
                R, p = kin.local[i]
                f[parent - 1] = f[parent - 1] + self._act_force(R, p, f[i])
        return ca.vertcat(*G)

    def forward_dynamics(self, kin: Kinematics, v: Sym, tau: Sym, gravity: bool = True) -> tuple[Sym, Sym]:
        """q̈ = ABA(q, q̇, τ) (n,) [rad/s²] of model (1), and T = ½ q̇ᵀ M q̇ [J]; without gravity if asked."""
        n = self.n
        base = self._base_acceleration() if gravity else ca.SX.zeros(6)
        vel: list[Sym] = []
        c: list[Sym] = []
        IA: list[Sym] = []
        pA: list[Sym] = []
        T: Sym = ca.SX(0)
        for i, joint in enumerate(self.joints):
            R, p = kin.local[i]
            S = self._subspace(i)
            vJ = S * v[i]
            vi = vJ if joint.parent == 0 else self._act_inv(R, p, vel[joint.parent - 1]) + vJ
            vel.append(vi)
            c.append(self._cross_motion(vi, vJ))
            I = ca.DM(self.inertias[i])
            h = I @ vi
            T = T + 0.5 * (vi.T @ h)[0]
            IA.append(ca.SX(I))
            pA.append(self._cross_force(vi, h))
        U: list[Sym] = [None] * n
        D: list[Sym] = [None] * n
        u: list[Sym] = [None] * n
        for i in reversed(range(n)):
            S = self._subspace(i)
            U[i] = IA[i] @ S
            D[i] = (S.T @ U[i])[0] + self.armature[i]
            u[i] = tau[i] - (S.T @ pA[i])[0]
            parent = self.joints[i].parent
            if parent > 0:
                R, p = kin.local[i]
                Ia = _symmetric(IA[i] - (U[i] @ U[i].T) / D[i])
                pa = pA[i] + Ia @ c[i] + U[i] * (u[i] / D[i])
                IA[parent - 1] = IA[parent - 1] + _congruence(R, p, Ia)
                pA[parent - 1] = pA[parent - 1] + self._act_force(R, p, pa)
        acc: list[Sym] = []
        qdd: list[Sym] = []
        for i, joint in enumerate(self.joints):
            R, p = kin.local[i]
            a_parent = base if joint.parent == 0 else acc[joint.parent - 1]
            ai = self._act_inv(R, p, a_parent) + c[i]
            qdd.append((u[i] - (U[i].T @ ai)[0]) / D[i])
            acc.append(ai + self._subspace(i) * qdd[i])
        return ca.vertcat(*qdd), T

    def solve_mass(self, kin: Kinematics, B: Sym) -> Sym:
        """M(q)⁻¹ B (n, k) for B (n, k): ABA with q̇ = 0 and no gravity, one column at a time."""
        zero = ca.SX.zeros(self.n)
        return ca.horzcat(
            *(self.forward_dynamics(kin, zero, B[:, j], gravity=False)[0] for j in range(B.shape[1]))
        )


def _symmetric(M: Sym) -> Sym:
    """The symmetric matrix of M's upper triangle: the entries below are not computed twice."""
    size = M.shape[0]
    rows = [[M[min(i, j), max(i, j)] for j in range(size)] for i in range(size)]
    return ca.vertcat(*(ca.horzcat(*row) for row in rows))


def _rotated(R: Sym, S: Sym) -> Sym:
    """R S Rᵀ of a symmetric S (3, 3): the upper triangle computed, the lower one mirrored."""
    M = R @ S
    entries: list[list[Sym]] = [[None] * 3 for _ in range(3)]
    for i in range(3):
        for j in range(i, 3):
            entries[i][j] = entries[j][i] = M[i, :] @ R[j, :].T
    return ca.vertcat(*(ca.horzcat(*row) for row in entries))


def _congruence(R: Sym, p: Sym, Ia: Sym) -> Sym:
    """Xᵀ Ia X (6, 6), X = [[Rᵀ, −Rᵀ p̂], [0, Rᵀ]] the motion transform of the parent into the child
    (:meth:`SymbolicRobot._act_inv`): an articulated inertia of the child in the parent's frame.
    With Ia = [[A, B], [Bᵀ, C]], A' = R A Rᵀ, B' = R B Rᵀ, C' = R C Rᵀ and P = p̂:

        [[A', B' − A' P], [(B' − A' P)ᵀ, C' + P B' + (P B')ᵀ − P A' P]].
    """
    A, B, C = Ia[:3, :3], Ia[:3, 3:], Ia[3:, 3:]
    A2, B2, C2 = _rotated(R, A), R @ B @ R.T, _rotated(R, C)
    P = _skew(p)
    upper = B2 - A2 @ P
    Q = P @ B2
    lower = _symmetric(C2 + Q + Q.T - P @ A2 @ P)
    return ca.vertcat(ca.horzcat(A2, upper), ca.horzcat(upper.T, lower))
