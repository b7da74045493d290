"""An environment pinforce does not have: a solid ball (a disc when p = 2) the tool presses on.

With d = X − c, the normal n = d/|d| out of the ball and the penetration δ = R − |d|:

    F = −n max(0, kₙ δ − b nᵀẊ)  if δ > 0,  else 0,     kₙ = nᵀ(Ke + ΔKe)n

Name it in a scenario as ``type = "ball:Ball"`` (this file beside the scenario). On the MuJoCo
plant (``[plant] type = "mujoco"``) its hook ``mujoco_geometry`` builds it as a sphere of radius
R − r (r the tool's) on springs Ke + ΔKe along the task axes, damping b.
"""

import numpy as np

from pinforce import DELTA_KE, KE, Environment, Key, RadialOffset, Surface, ops


class Ball(Environment):
    title = "ball"
    KEYS = (
        KE,
        DELTA_KE,
        Key("center", "vector", unit="m", doc="centre c, in task coordinates"),
        Key("radius", "number", unit="m", doc="radius R", minimum=0.0, exclusive=True),
        Key("depth", "number", 0.01, "m", "the reference lies this far inside", minimum=0.0),
        Key("damping", "number", 5.0, "N·s/m", "normal damping b", minimum=0.0),
    )

    def __init__(self, center, radius, Ke, delta_Ke, depth, damping) -> None:
        self.center = np.asarray(center, dtype=float)
        super().__init__(Ke, delta_Ke, self.center.size)
        self.radius, self.depth, self.damping = radius, depth, damping

    @classmethod
    def from_params(cls, params, context):
        return cls(params.center, params.radius, params.Ke, params.delta_Ke, params.depth, params.damping)

    def to_params(self):
        return {
            **super().to_params(),
            "center": self.center.tolist(),
            "radius": self.radius,
            "depth": self.depth,
            "damping": self.damping,
        }

    def mujoco_geometry(self, scene):
        """The MuJoCo plant's hook: a sphere on the spring Ke + ΔKe, the tool touching it at δ = 0."""
        import mujoco

        mount = scene.spring_mount(self.center, self.stiffness, self.damping)
        size = [self.radius - scene.tool_radius, 0.0, 0.0]
        scene.contact_geom(mount, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=size)

    def compute_force(self, X, Xdot, ref):
        # written with pinforce.ops, so that it also runs on CasADi symbols (compiled, docs/extending.md)
        n = self.normal(X)
        depth = self.radius - ops.norm(X - self.center)
        magnitude = ops.dot(n, ops.mul(self.stiffness, n)) * depth - self.damping * ops.dot(n, Xdot)
        return ops.where(depth > 0.0, -ops.maximum(magnitude, 0.0) * n, ops.zeros_like(n))

    def normal(self, X):
        d = X - self.center
        return d / ops.maximum(ops.norm(d), 1e-12)

    def penetration(self, X):
        return self.radius - np.linalg.norm(np.atleast_2d(X) - self.center, axis=1)

    def press(self, trajectory):
        return RadialOffset(trajectory, self.center, -self.depth)

    def expected_force(self, Xd):
        n = np.atleast_2d(Xd) - self.center
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        return np.einsum("ki,ij,kj->k", n, self.Ke, n) * self.depth

    def surface(self, near):
        phi = np.linspace(0.0, 2.0 * np.pi, 97)
        ring = self.center[:2] + self.radius * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        return Surface(ring, np.array([[i, i + 1] for i in range(96)])) if self.p == 2 else None
