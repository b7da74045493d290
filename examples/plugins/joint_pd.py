"""A controller pinforce does not have: joint-space PD with gravity compensation on the IK of the reference.

    q_d ← q_d ⊕ J⁺(q_d) (Xd − h(q_d)),   q̇_d = J⁺(q_d) Ẋd      (one Newton step per call)
    U   = Kp (q_d ⊖ q) + Kv (q̇_d − q̇) + G(q)

Name it in a scenario as ``type = "joint_pd:JointPD"`` (this file beside the scenario).
"""

import numpy as np

from pinforce import Controller, ControlOutput, Key, Term, ops
from pinforce.matrices import as_matrix


class JointPD(Controller):
    title = "joint-space PD on the inverse kinematics of the reference"
    KEYS = (
        Key("Kp_joint", "gain", 100.0, "N·m/rad", "joint stiffness: scalar, per joint or n x n", minimum=0.0),
        Key("Kv_joint", "gain", 10.0, "N·m·s/rad", "joint damping: scalar, per joint or n x n", minimum=0.0),
    )
    STATE = ("q_d",)  # the reference posture, one IK step per call from the last
    TERMS = (
        Term("U_joint_pd", "N·m", "Kp (q_d ⊖ q) + Kv (q̇_d − q̇)"),
        Term("joint_error", "rad", "|q_d ⊖ q|", "1"),
    )

    def __init__(self, model, q0, Kp, Kv) -> None:
        self.model, self.q_d = model, np.array(q0, dtype=float)
        self.Kp, self.Kv = as_matrix("Kp_joint", Kp, model.n), as_matrix("Kv_joint", Kv, model.n)

    @classmethod
    def from_params(cls, params, context):
        return cls(context.model, context.q0, params.Kp_joint, params.Kv_joint)

    def compute(self, state, ref):
        # written with pinforce.ops and the model's own methods, so that it also runs on CasADi
        # symbols (compiled, docs/extending.md); q_d, which each call moves, is its STATE
        model = self.model
        J_pinv = ops.pinv(model.jacobian(self.q_d))
        self.q_d = model.integrate(self.q_d, J_pinv @ (ref.Xd - model.position(self.q_d)))
        v_d = ops.pinv(model.jacobian(self.q_d)) @ ref.Xd_dot
        e = model.difference(state.q, self.q_d)
        U_pd = self.Kp @ e + self.Kv @ (v_d - state.v)
        return ControlOutput(U_pd + state.G, (U_pd, ops.norm(e)))
