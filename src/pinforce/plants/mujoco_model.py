"""Is MuJoCo's model the arm of Pinocchio's? Body by body: masses, inertias, joints, limits.

Both sides lump what is rigidly attached. Pinocchio keeps a fixed link as a frame and adds its
inertia to the joint that carries it (``model.inertias[j]``, also for joints locked by
``pin.buildReducedModel``); MuJoCo's compiler merges such bodies (``fusestatic``) or keeps them as
bodies without a joint. So a *mobile body* is, on each side, everything moved by one joint,
named after the link the joint carries, and the two are compared in the world frame at the
reference configuration (every joint at 0, MuJoCo's ``qpos0``; locked joints at their value):

- mass m [kg];
- centre of mass c (3,) [m];
- inertia about the centre of mass in world axes, Ī = R diag(I₁, I₂, I₃) Rᵀ (3, 3) [kg·m²]:
  MuJoCo stores the principal moments (``body_inertia``) and axes (``ximat``, R), Pinocchio the
  full tensor in the joint frame, turned to the world by ``oMi``; rigid bodies add by the
  parallel-axis theorem (``pin.Inertia.__add__``);
- the joint's unit twist (6,) in the world: [p × a; a] of a hinge of axis a through p
  (its velocity at the world's origin and its angular velocity), [a; 0] of a slide, so that both
  the axis and its line are compared (Pinocchio: the joint's column of the world Jacobian);
- the joint's position limits [rad or m] (none: MuJoCo ``limited`` off, pinforce lo = hi = 0);
- and the gravity (3,) [m/s²].

Each quantity agrees within ``tol`` relative to its magnitude, |a − b| ≤ tol · max(|a|, |b|)
(norms over the vector or tensor). The first difference is a :class:`PinforceError` of one
line naming the body, the quantity and both values.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from pinforce.errors import PinforceError

HINGE, SLIDE = 3, 2  # mujoco.mjtJoint.mjJNT_HINGE, mjJNT_SLIDE (the arm's joint types)


class MobileBody(NamedTuple):
    """One side's view of a body moved by one joint, in the world at the reference configuration."""

    joint: str
    kind: str  # "revolute" or "prismatic"
    inertia: pin.Inertia  # the lumped body, in world axes about the world's origin
    twist: np.ndarray  # (6,) [linear at the origin; angular] per unit joint velocity
    limits: tuple[float, float] | None  # [rad or m], None when the joint has none
    joint_dynamics: tuple[float, float, float]  # the joint's armature, viscous damping, dry friction
    lumped: tuple[str, ...] = ()  # the links rigidly attached to it, that it carries with it


def check_same_model(
    pin_model: pin.Model,
    mj_model: Any,
    *,
    tol: float = 1e-9,
    locked_joints: Sequence[tuple[str, float]] = (),
    names: Mapping[str, str] | None = None,
    environment: Collection[str] = (),
) -> None:
    """Raise :class:`PinforceError` at the first difference :func:`model_differences` finds."""
    found = model_differences(
        pin_model, mj_model, tol=tol, locked_joints=locked_joints, names=names, environment=environment
    )
    if found:
        raise PinforceError(found[0])


def model_differences(
    pin_model: pin.Model,
    mj_model: Any,
    *,
    tol: float = 1e-9,
    locked_joints: Sequence[tuple[str, float]] = (),
    names: Mapping[str, str] | None = None,
    environment: Collection[str] = (),
) -> list[str]:
    """Every difference beyond ``tol`` between the two models, one line each (empty: the same arm).

    ``locked_joints`` (name, value [rad or m]) are MuJoCo joints that Pinocchio's model has locked
    (``[robot] locked_joints``, the Panda's fingers): MuJoCo's bodies behind them count as rigidly
    attached, at that value. ``names`` maps MuJoCo's body and joint names to Pinocchio's where
    the two files name them differently (franky-sim's ``fr3_link1`` is ``link1``).
    ``environment`` names MuJoCo bodies that are not the arm (a plant's wall plate on its sprung
    slide), each with the bodies below it: left out, they must hang from the world, not the arm.
    """
    ours = pinocchio_bodies(pin_model)
    theirs = mujoco_bodies(mj_model, locked_joints, names, environment)
    found = [
        f"body '{name}' is moved by a joint in {side} only (a body a joint carries is named after its link)"
        for side, name in [("Pinocchio", n) for n in ours if n not in theirs]
        + [("MuJoCo", n) for n in theirs if n not in ours]
    ]
    for name in [n for n in ours if n in theirs]:  # in Pinocchio's joint order
        found += _body_differences(f"body '{name}'", ours[name], theirs[name], tol)
    found += _differs("the world", "gravity [m/s²]", pin_model.gravity.linear, mj_model.opt.gravity, tol)
    return found


def _body_differences(where: str, a: MobileBody, b: MobileBody, tol: float) -> list[str]:
    """The differences of one mobile body (a: Pinocchio's, b: MuJoCo's), one line each."""
    if (a.joint, a.kind) != (b.joint, b.kind):
        return [f"{where}: moved by {a.kind} joint '{a.joint}' in Pinocchio, {b.kind} '{b.joint}' in MuJoCo"]
    if a.lumped:
        where += f" (with {', '.join(a.lumped)} rigidly attached)"
    joint = f"joint '{a.joint}'"
    found = _differs(where, "mass [kg]", a.inertia.mass, b.inertia.mass, tol)
    found += _differs(where, "centre of mass [m]", a.inertia.lever, b.inertia.lever, tol)
    found += _differs(
        where, "inertia about the centre of mass [kg·m²]", _central(a.inertia), _central(b.inertia), tol
    )
    found += _differs(where, f"twist of {joint} (its axis line)", a.twist, b.twist, tol)
    if (a.limits is None) != (b.limits is None):
        found.append(
            f"{where}: {joint} limits {a.limits or 'none'} in Pinocchio, {b.limits or 'none'} in MuJoCo"
        )
    elif a.limits is not None and b.limits is not None:
        found += _differs(where, f"limits of {joint} [rad or m]", a.limits, b.limits, tol)
    for k, what in enumerate(
        ("armature [kg·m² or kg]", "damping [N·m·s/rad or N·s/m]", "friction [N·m or N]")
    ):
        found += _differs(where, f"{what} of {joint}", a.joint_dynamics[k], b.joint_dynamics[k], tol)
    return found


def _central(inertia: pin.Inertia) -> np.ndarray:
    """The rotational inertia about the centre of mass (3, 3) [kg·m²]."""
    return np.asarray(inertia.inertia, dtype=float)


def _differs(where: str, what: str, a: Any, b: Any, tol: float) -> list[str]:
    """[] if |a − b| ≤ tol · max(|a|, |b|), else the one line that gives both values."""
    a, b = np.atleast_1d(np.asarray(a, dtype=float)), np.atleast_1d(np.asarray(b, dtype=float))
    scale = max(float(np.linalg.norm(a)), float(np.linalg.norm(b)))
    if float(np.linalg.norm(a - b)) > tol * scale:
        show = ("[" + " ".join(f"{x:.12g}" for x in v.ravel()) + "]" for v in (a, b))
        return [f"{where}: {what} differs: Pinocchio {next(show)}, MuJoCo {next(show)}"]
    return []


def pinocchio_bodies(model: pin.Model) -> dict[str, MobileBody]:
    """Pinocchio's mobile bodies by the name of the link each joint carries, at q = neutral."""
    data = model.createData()
    q = pin.neutral(model)
    pin.forwardKinematics(model, data, q)
    J = np.reshape(pin.computeJointJacobians(model, data, q), (6, model.nv))  # world frame (one joint: (6,))
    bodies: dict[str, MobileBody] = {}
    for j in range(1, model.njoints):
        joint = model.joints[j]
        kind = _pinocchio_kind(joint.shortname())
        if kind is None or joint.nv != 1:
            raise PinforceError(
                f"joint '{model.names[j]}' is a {joint.shortname()}; the model check compares revolute "
                "and prismatic joints only"
            )
        joint_frame = model.getFrameId(model.names[j], pin.FrameType.JOINT)
        links = [f for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == j]
        carried = [f.name for f in links if f.parentFrame == joint_frame]
        name = carried[0] if carried else model.names[j]
        lumped = tuple(f.name for f in links if f.name != name)
        iv = joint.idx_v
        dynamics = (float(model.armature[iv]), float(model.damping[iv]), float(model.friction[iv]))
        lo, hi = float(model.lowerPositionLimit[joint.idx_q]), float(model.upperPositionLimit[joint.idx_q])
        limits = (lo, hi) if lo < hi and max(abs(lo), abs(hi)) < 1e300 else None
        inertia = data.oMi[j].act(model.inertias[j])
        bodies[name] = MobileBody(model.names[j], kind, inertia, np.array(J[:, iv]), limits, dynamics, lumped)
    return bodies


def _pinocchio_kind(shortname: str) -> str | None:
    """'revolute' or 'prismatic' for Pinocchio's one-axis joints, else None."""
    if shortname.startswith(("JointModelR", "JointModelRevolute")) and "Unbounded" not in shortname:
        return "revolute" if not shortname.startswith("JointModelRUB") else None
    if shortname.startswith(("JointModelP", "JointModelPrismatic")) and shortname != "JointModelPlanar":
        return "prismatic"
    return None


def mujoco_bodies(
    mj_model: Any,
    locked_joints: Sequence[tuple[str, float]] = (),
    names: Mapping[str, str] | None = None,
    environment: Collection[str] = (),
) -> dict[str, MobileBody]:
    """MuJoCo's mobile bodies at qpos0 (locked joints at their value), each with the bodies rigidly
    attached to it lumped in; bodies and joints by their name, or by its image in ``names``; the
    ``environment`` bodies and those below them left out (:class:`PinforceError` if one is not
    a body, or hangs from the arm)."""
    import mujoco

    m, rename = mj_model, (names or {}).get
    body_name = [rename(m.body(b).name, m.body(b).name) for b in range(m.nbody)]
    joint_name = [rename(m.joint(j).name, m.joint(j).name) for j in range(m.njnt)]
    locked = dict(locked_joints)
    if set(locked) - set(joint_name):
        raise PinforceError(
            f"locked joints {sorted(set(locked) - set(joint_name))} are not joints of the MuJoCo model; "
            f"it has {', '.join(joint_name)}"
        )
    data = mujoco.MjData(m)
    data.qpos[:] = m.qpos0
    for k, name in enumerate(joint_name):
        if name in locked:
            data.qpos[m.jnt_qposadr[k]] = locked[name]
    mujoco.mj_kinematics(m, data)
    apart = _environment_bodies(m, body_name, environment)
    moving = {
        b: None if b in apart else _moving_joint(m, b, [joint_name[j] in locked for j in range(m.njnt)])
        for b in range(m.nbody)
    }
    root = {}  # body -> the mobile body it moves with (0: the world)
    for b in range(m.nbody):
        r = b
        while r and moving[r] is None:
            r = int(m.body_parentid[r])
        root[b] = r
    inertias: dict[int, pin.Inertia] = {}
    for b in (b for b in range(1, m.nbody) if b not in apart):
        R = data.ximat[b].reshape(3, 3)
        body = pin.Inertia(float(m.body_mass[b]), data.xipos[b].copy(), R @ np.diag(m.body_inertia[b]) @ R.T)
        inertias[root[b]] = inertias[root[b]] + body if root[b] in inertias else body
    bodies: dict[str, MobileBody] = {}
    for b, j in moving.items():
        if j is None:
            continue
        axis, anchor = data.xaxis[j].copy(), data.xanchor[j].copy()
        hinge = m.jnt_type[j] == HINGE
        twist = np.concatenate((np.cross(anchor, axis), axis) if hinge else (axis, np.zeros(3)))
        limits = (float(m.jnt_range[j][0]), float(m.jnt_range[j][1])) if m.jnt_limited[j] else None
        d = m.jnt_dofadr[j]
        dynamics = (float(m.dof_armature[d]), float(m.dof_damping[d]), float(m.dof_frictionloss[d]))
        lumped = tuple(body_name[c] for c in range(m.nbody) if root[c] == b and c != b)
        inertia = inertias.get(b, pin.Inertia.Zero())
        kind = "revolute" if hinge else "prismatic"
        bodies[body_name[b]] = MobileBody(joint_name[j], kind, inertia, twist, limits, dynamics, lumped)
    for b in apart:
        parent = int(m.body_parentid[b])
        if parent not in apart and root[parent] != 0:
            raise PinforceError(
                f"environment body '{body_name[b]}' hangs from the arm's body '{body_name[root[parent]]}'; "
                "what the arm carries is part of the arm"
            )
    return bodies


def _environment_bodies(m: Any, body_name: Sequence[str], environment: Collection[str]) -> set[int]:
    """The ids of the ``environment`` bodies and of every body below them (MuJoCo lists a body
    after its parent)."""
    unknown = set(environment) - set(body_name)
    if unknown:
        raise PinforceError(f"environment bodies {sorted(unknown)} are not bodies of the MuJoCo model")
    apart: set[int] = set()
    for b in range(1, m.nbody):
        if body_name[b] in environment or int(m.body_parentid[b]) in apart:
            apart.add(b)
    return apart


def _moving_joint(m: Any, body: int, locked: Sequence[bool]) -> int | None:
    """The id of the one joint that moves ``body`` relative to its parent, or None (welded or
    locked); :class:`PinforceError` for what the arm cannot have."""
    joints = [j for j in range(m.body_jntadr[body], m.body_jntadr[body] + m.body_jntnum[body])]
    joints = [j for j in joints if not locked[j]] if body else []
    if not joints:
        return None
    name = m.body(body).name
    if len(joints) > 1:
        raise PinforceError(
            f"MuJoCo body '{name}' has {len(joints)} joints; give each joint a body of its own"
        )
    j = joints[0]
    if m.jnt_type[j] not in (HINGE, SLIDE):
        joint = f"joint '{m.joint(j).name}'" if m.joint(j).name else f"joint #{j} (unnamed)"
        raise PinforceError(
            f"MuJoCo {joint} of body '{name or f'#{body}'}' is neither a hinge nor a slide, which an arm "
            "is made of"
        )
    if m.qpos0[m.jnt_qposadr[j]] != 0.0:
        raise PinforceError(
            f"MuJoCo joint '{m.joint(j).name}' has ref {m.qpos0[m.jnt_qposadr[j]]:g}; pinforce reads joints "
            "whose reference position is 0 (remove ref and turn the body instead)"
        )
    return j
