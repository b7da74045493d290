"""Gains of law (8)-(9) as a validated value object, and condition (10)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinforce.control.base import Precondition
from pinforce.errors import InvalidGain
from pinforce.matrices import as_matrix, check_gain, fmt, min_eigenvalue
from pinforce.schema import Key


@dataclass(frozen=True)
class RobustGains:
    """Gains of law (8)-(9), validated at construction.

    Kp, Kv, Lambda: (p, p) symmetric [N/m], [N·s/m], [1/s]; Kv and Lambda positive
    definite, Kp positive semidefinite. K: scalar ≥ 0 [N·s²/m²] (K = 0 removes the
    robust term and leaves the PD law). C: (p,) weights of sigma (9). For a pose task p
    counts the rotation rows too ([N·m/rad], [N·m·s/rad] there).
    """

    Kp: np.ndarray
    Kv: np.ndarray
    Lambda: np.ndarray
    K: float
    C: np.ndarray

    @classmethod
    def from_values(
        cls, p: int, Kp: object, Kv: object, Lambda: object, K: object, C: object, r: int = 0, **rot: object
    ) -> RobustGains:
        """Build from per-axis lists, scalars or matrices, for a task of p position and r rotation rows
        (:func:`task_gain`; ``rot`` holds Kp_rot, Kv_rot, Lambda_rot). σ (9) weighs the position
        rows unless C has all p + r entries."""
        c = np.asarray(C, dtype=float)
        if c.ndim == 0:
            c = np.full(p, float(c))
        if r and c.shape == (p,):
            c = np.concatenate((c, np.zeros(r)))
        k = np.asarray(K, dtype=float)
        if k.ndim != 0:
            raise InvalidGain(f"gain K must be a scalar, got shape {k.shape}")
        return cls(
            task_gain("Kp", Kp, rot.get("Kp_rot", []), p, r),
            task_gain("Kv", Kv, rot.get("Kv_rot", []), p, r),
            task_gain("Lambda", Lambda, rot.get("Lambda_rot", []), p, r, same_units=True),
            float(k),
            c,
        )

    def __post_init__(self) -> None:
        p = self.Kp.shape[0]
        check_gain("Kp", self.Kp, p, definite=False)
        check_gain("Kv", self.Kv, p, definite=True, note=" (condition (10))")
        check_gain("Lambda", self.Lambda, p, definite=True)
        if self.C.shape != (p,):
            raise InvalidGain(f"gain C has shape {self.C.shape}; expected ({p},), one weight per task axis")
        if not (np.isfinite(self.K) and self.K >= 0.0):
            raise InvalidGain(f"gain K must be a finite scalar >= 0, got {self.K}")

    @property
    def p(self) -> int:
        return int(self.Kp.shape[0])


def task_gain(
    name: str, value: object, rotation: object, p: int, r: int, same_units: bool = False
) -> np.ndarray:
    """A gain (p + r, p + r) of a task with p position rows and r rotation rows.

    ``value`` is the whole task's (p + r entries, or a matrix), or, with ``rotation`` the
    gain ``{name}_rot`` of the rotation rows, the position block's (p entries, a matrix
    or a scalar): the gain is then block-diagonal. ``rotation`` is ``[]`` when not given;
    a gain whose rows share one unit (``same_units``, Λ [1/s]) then has the mean of the
    position block's diagonal on the rotation rows. Raises :class:`InvalidGain` saying
    which to give.
    """
    given = np.size(np.asarray(rotation, dtype=float)) > 0
    if r == 0:
        if given:
            raise InvalidGain(
                f"gain {name}_rot is for the rotation rows of a pose task; set robot.rotation_axes "
                f"(e.g. 'xyz') or remove {name}_rot"
            )
        return as_matrix(name, value, p)
    a = np.asarray(value, dtype=float)
    if a.shape in ((p + r,), (p + r, p + r)):
        if given:
            raise InvalidGain(f"gain {name} has all {p + r} task rows already; remove {name}_rot")
        return as_matrix(name, a, p + r)
    if not given and same_units:
        rotation = float(np.mean(np.diag(as_matrix(name, a, p))))
    elif not given:
        raise InvalidGain(
            f"gain {name} is for the {p} position rows; give {name}_rot for the {r} rotation rows too, "
            f"or {p + r} entries in {name}"
        )
    out = np.zeros((p + r, p + r))
    out[:p, :p] = as_matrix(name, a, p)
    out[p:, p:] = as_matrix(f"{name}_rot", rotation, r)
    return out


def padded(K: np.ndarray, size: int) -> np.ndarray:
    """The environment's (p, p) stiffness as a (size, size) task matrix: zero on the rotation rows,
    where no environment acts."""
    p = K.shape[0]
    if p == size:
        return K
    out = np.zeros((size, size))
    out[:p, :p] = K
    return out


def stiffness_condition(
    key: str, title: str, K: np.ndarray, label: str, hint: str, *, also: bool = True, more: str = ""
) -> Precondition:
    """That the stiffness K (p, p) [N/m], called ``label`` in messages, be positive definite (and
    ``also`` hold); the margin is its smallest eigenvalue, ``more`` adds to the detail."""
    eig = np.linalg.eigvalsh(0.5 * (K + K.T))
    margin = float(eig.min())
    return Precondition(
        key=key,
        title=title,
        holds=bool(margin > 0.0 and also),
        margin=margin,
        eigenvalues=eig,
        detail=f"eigenvalues of {label} = {fmt(eig)} (margin {margin:.6g} N/m){more}",
        hint=hint,
    )


def condition_10(Kp: np.ndarray, Kv: np.ndarray, Ke: np.ndarray, delta_Ke: np.ndarray) -> Precondition:
    """Condition (10): ΔKe − Kp + Ke < 0 (i.e. K1 = Kp − Ke − ΔKe positive definite) and Kv > 0.

    Ke, ΔKe (p, p) [N/m] act on the p position rows; Kp, Kv (p + r, p + r) may have r rotation
    rows too (a pose task), where the environment has no stiffness (:func:`padded`): there (10)
    asks that the rotation block of Kp be positive definite (docs/pose.md). It holds if K1 and Kv
    are positive definite as wholes. Reported by block, each in its own unit (``extra``):

    - ``margin``: the smallest eigenvalue of K1's position block [N/m]; ``margin_rot``: of its
      rotation block [N·m/rad], None without rotation rows;
    - ``kv_min``: the smallest eigenvalue of Kv's position block [N·s/m]; ``kv_rot_min``: of its
      rotation block [N·m·s/rad], None without rotation rows.
    """
    p, size = Ke.shape[0], Kp.shape[0]
    K1 = Kp - padded(Ke, size) - padded(delta_Ke, size)
    K1 = 0.5 * (K1 + K1.T)
    whole = np.linalg.eigvalsh(K1)
    kv_whole = min_eigenvalue(Kv)
    margin, kv_min = float(whole.min()), kv_whole
    detail = f"eigenvalues of Kp - Ke - dKe = {fmt(whole)} (margin {margin:.6g} N/m)"
    kv = f"smallest eigenvalue of Kv = {kv_min:.6g} N·s/m"
    margin_rot = kv_rot_min = None
    if size > p:
        eig, eig_rot = np.linalg.eigvalsh(K1[:p, :p]), np.linalg.eigvalsh(K1[p:, p:])
        margin, margin_rot = float(eig.min()), float(eig_rot.min())
        kv_min, kv_rot_min = min_eigenvalue(Kv[:p, :p]), min_eigenvalue(Kv[p:, p:])
        detail = (
            f"eigenvalues of Kp - Ke - dKe = {fmt(eig)} on the position rows (margin {margin:.6g} N/m), "
            f"{fmt(eig_rot)} on the rotation rows (margin {margin_rot:.6g} N·m/rad)"
        )
        if np.any(K1[:p, p:]) or np.any(K1[p:, :p]):
            detail += f", {fmt(whole)} for the whole, coupled matrix"
        kv = (
            f"smallest eigenvalue of Kv = {kv_min:.6g} N·s/m on the position rows, "
            f"{kv_rot_min:.6g} N·m·s/rad on the rotation rows"
        )
        if kv_whole < min(kv_min, kv_rot_min):
            kv += f", {kv_whole:.6g} for the whole, coupled matrix"
    rot_broken = margin_rot is not None and margin_rot <= 0.0
    return Precondition(
        key="condition_10",
        title="condition (10)",
        holds=bool(whole.min() > 0.0 and kv_whole > 0.0),
        margin=margin,
        eigenvalues=whole,
        detail=f"{detail}, {kv}",
        hint="raise Kp_rot" if rot_broken and margin > 0.0 else "raise Kp",
        extra=(("margin_rot", margin_rot), ("kv_min", kv_min), ("kv_rot_min", kv_rot_min)),
    )


STIFFNESS_MAX = 1e9  # [N/m], beyond any arm's task stiffness or any contact's
DAMPING_MAX = 1e7  # [N·s/m]

KP = Key("Kp", "gain", unit="N/m", doc="task-space stiffness", minimum=0.0, maximum=STIFFNESS_MAX)
KV = Key(
    "Kv", "gain", unit="N·s/m", doc="task-space damping", minimum=0.0, exclusive=True, maximum=DAMPING_MAX
)
KP_ROT = Key("Kp_rot", "gain", [], "N·m/rad", "rotational stiffness of a pose task", minimum=0.0, maximum=1e7)
KV_ROT = Key("Kv_rot", "gain", [], "N·m·s/rad", "rotational damping of a pose task", minimum=0.0, maximum=1e6)
LAMBDA_ROT = Key(
    "Lambda_rot",
    "gain",
    [],
    "1/s",
    "Λ of a pose task's rotation rows; the mean of Lambda's diagonal if empty",
    minimum=0.0,
    exclusive=True,
    maximum=1e6,
)
LAMBDA = Key(
    "Lambda",
    "gain",
    unit="1/s",
    doc="Λ of the sliding variable (9)",
    minimum=0.0,
    exclusive=True,
    maximum=1e6,
)
