"""A trajectory displaced into a surface: how a wall presses the reference ``depth`` beyond itself.

A wall whose reference lies ``depth`` inside it is pushed on with about Ke × depth
(the force a designer expects). Each wall presses the given trajectory in the way
its shape asks: a plane shifts it along its normal, a round wall offsets it radially.
"""

from __future__ import annotations

import numpy as np

from pinforce.world.trajectories.base import Law, Plane, Reference, Samples, Trajectory


class Shifted(Trajectory):
    """The trajectory moved by a constant offset: Xd + o, with Ẋd and Ẍd unchanged.

    Args:
        inner: the trajectory. offset: o (p,) [m].
    """

    title = "shifted trajectory"

    def __init__(self, inner: Trajectory, offset: np.ndarray) -> None:
        self.inner = inner
        self.offset = np.asarray(offset, dtype=float).copy()
        self.duration = inner.duration

    @property
    def p(self) -> int:
        return self.inner.p

    @property
    def time_law(self) -> Law:
        return self.inner.time_law

    def sample(self, t: float) -> Reference:
        ref = self.inner.sample(t)
        return Reference(ref.Xd + self.offset, ref.Xd_dot, ref.Xd_ddot)

    def sample_many(self, t: np.ndarray) -> Samples:
        inner = self.inner.sample_many(t)
        return Samples.of(inner.Xd + self.offset, inner.Xd_dot, inner.Xd_ddot, len(t))

    def circle(self) -> tuple[np.ndarray, float] | None:
        circle = self.inner.circle()
        return None if circle is None else (circle[0] + self.offset, circle[1])

    def plane(self) -> Plane | None:
        plane = self.inner.plane()
        return None if plane is None else plane._replace(origin=plane.origin + self.offset)


class RadialOffset(Trajectory):
    """The trajectory moved ``depth`` away from a centre c: Xd' = Xd + δ n, n = (Xd − c)/|Xd − c|.

    With d = Xd − c, ρ = |d|, ρ̇ = nᵀḋ and ρ̈ = ṅᵀḋ + nᵀd̈:

        ṅ = (ḋ − n ρ̇)/ρ,    n̈ = (d̈ − n ρ̈ − 2 ṅ ρ̇)/ρ,
        Ẋd' = Ẋd + δ ṅ,      Ẍd' = Ẍd + δ n̈.

    A circle about c of radius r becomes the circle of radius r + δ.

    Args:
        inner: the trajectory, never through c. center: c (p,) [m]. depth: δ [m].
    """

    title = "radially offset trajectory"

    def __init__(self, inner: Trajectory, center: np.ndarray, depth: float) -> None:
        self.inner = inner
        self.center = np.asarray(center, dtype=float).copy()
        self.depth = float(depth)
        self.duration = inner.duration

    @property
    def p(self) -> int:
        return self.inner.p

    @property
    def time_law(self) -> Law:
        return self.inner.time_law

    def sample(self, t: float) -> Reference:
        return self._one(t)

    def sample_many(self, t: np.ndarray) -> Samples:
        ref = self.inner.sample_many(t)
        d, d_dot, d_ddot = ref.Xd - self.center, ref.Xd_dot, ref.Xd_ddot  # (N, p)
        rho = np.sqrt(np.einsum("ij,ij->i", d, d))[:, None]
        n = d / rho
        rho_dot = np.einsum("ij,ij->i", n, d_dot)[:, None]
        n_dot = (d_dot - n * rho_dot) / rho
        rho_ddot = (np.einsum("ij,ij->i", n_dot, d_dot) + np.einsum("ij,ij->i", n, d_ddot))[:, None]
        n_ddot = (d_ddot - n * rho_ddot - 2.0 * rho_dot * n_dot) / rho
        delta = self.depth
        return Samples.of(ref.Xd + delta * n, d_dot + delta * n_dot, d_ddot + delta * n_ddot, len(t))

    def circle(self) -> tuple[np.ndarray, float] | None:
        circle = self.inner.circle()
        if circle is None or not np.allclose(circle[0], self.center, rtol=0.0, atol=1e-12):
            return None
        return circle[0], circle[1] + self.depth

    def plane(self) -> Plane | None:
        """The inner path's plane, if the centre lies in it (the offset then stays in it)."""
        plane = self.inner.plane()
        if plane is None or abs(float((self.center - plane.origin) @ plane.n)) > 1e-12:
            return None
        return plane
