"""The contact force from measured joint torques against a known applied force: on pinforce's own FR3
(Pinocchio's dynamics, RK4), and on franky-sim's MuJoCo FR3 with its drive losses, the way franky-sim
applies and reports the torque (τ_J = the torque applied, its wrench estimate zero)."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import pinocchio as pin
import pytest

from helpers import ROOT
from pinforce.plants.franka.approach import FR3_KD, FR3_KP
from pinforce.plants.franka.wrench import KEYS, ContactEstimate, MomentumObserver
from pinforce.robot.model import Robot
from pinforce.scenario.build import load_robot
from pinforce.scenario.load import load_scenario
from pinforce.schema import Params

pytest.importorskip("franky_sim")

PERIOD = 1e-3  # [s]
Q0 = np.array([0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785])  # fr3_table's start seed [rad]
F = np.array([1.0, -2.0, -5.0])  # [N] the tool's force on the environment (world axes)
SIGNS = np.array([1.0, -1.0, 1.0, 1.0, 1.0, -1.0, 1.0])  # a motion that moves every joint


@pytest.fixture(scope="module")
def fr3() -> Robot:
    """fr3_table's FR3: the URDF of franky-sim with the hand as its payload."""
    return load_robot(load_scenario(ROOT / "examples" / "scenarios" / "fr3_table.toml"))


def params(**overrides: object) -> Params:
    return Params({**{key.name: key.default for key in KEYS}, **overrides})


Reference = Callable[[float], tuple[np.ndarray, np.ndarray]]


def at_rest(t: float) -> tuple[np.ndarray, np.ndarray]:
    return Q0, np.zeros(7)


def swinging(t: float) -> tuple[np.ndarray, np.ndarray]:
    """Every joint ±0.2 rad at 0.5 Hz: up to 0.63 rad/s, turning back at t = 0.5, 1.5 s."""
    return Q0 + 0.2 * SIGNS * np.sin(np.pi * t), 0.2 * np.pi * SIGNS * np.cos(np.pi * t)


def sliding(t: float) -> tuple[np.ndarray, np.ndarray]:
    """Every joint at 0.1 rad/s, one way: its dry friction never turns."""
    return Q0 + 0.1 * SIGNS * t, 0.1 * SIGNS


class Run(NamedTuple):
    """A run's estimates F̂ (steps, 3) [N], and F̃ (steps, 3) [N]: the true τ_ext = −J(q)ᵀ F through the
    observer's own lag, r̃ ← r̃ + K_O h (τ̄_ext − r̃) (τ̄_ext its mean over the period), then −(Jᵀ)⁺ r̃."""

    force: np.ndarray
    lagged: np.ndarray
    last: ContactEstimate

    def error(self, force: np.ndarray) -> np.ndarray:
        """|F̂ − F| (steps,) [N]."""
        return np.linalg.norm(self.force - force, axis=1)

    def model_error(self) -> np.ndarray:
        """|F̂ − F̃| (steps,) [N]: what is not the lag."""
        return np.linalg.norm(self.force - self.lagged, axis=1)


class Recorder:
    """Collects F̂ and the lagged truth F̃ of a run (see :class:`Run`)."""

    def __init__(self, observer: MomentumObserver, force: np.ndarray, q: np.ndarray) -> None:
        self.observer, self.force = observer, force
        self.r_lag, self.tau_ext = np.zeros(len(q)), self.true_tau_ext(q)
        self.estimates: list[ContactEstimate] = []
        self.lagged: list[np.ndarray] = []

    def true_tau_ext(self, q: np.ndarray) -> np.ndarray:
        o = self.observer
        J = pin.computeFrameJacobian(o.model, o.data, q, o.frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        return -J.T @ self.force

    def add(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> None:
        o = self.observer
        tau_ext = self.true_tau_ext(q)
        self.r_lag = self.r_lag + o.K_O * PERIOD * (0.5 * (tau_ext + self.tau_ext) - self.r_lag)
        self.tau_ext = tau_ext
        self.lagged.append(o.contact(q, self.r_lag).force)
        self.estimates.append(o.contact(q, o.update(q, v, tau, PERIOD)))

    def run(self) -> Run:
        return Run(np.array([e.force for e in self.estimates]), np.array(self.lagged), self.estimates[-1])


def run_pinocchio(
    robot: Robot, observer: MomentumObserver, force: np.ndarray, ref: Reference, steps: int
) -> Run:
    """pinforce's own plant: M q̈ + H + G = τ − Jᵀ F (model (1)), τ held over each period, RK4 in 10
    substeps; τ = G + M (Kp e + Kd ė) tracks ``ref``."""
    model, data = robot.model, robot.model.createData()
    frame = model.getFrameId("link8")

    def acceleration(q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        return pin.aba(model, data, q, v, tau - J.T @ force)

    q, v, h = Q0.copy(), np.zeros(7), PERIOD / 10
    observer.start(q, v)
    record = Recorder(observer, force, q)
    for k in range(steps):
        q_ref, v_ref = ref(k * PERIOD)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        tau = pin.computeGeneralizedGravity(model, data, q) + M @ (400.0 * (q_ref - q) + 40.0 * (v_ref - v))
        for _ in range(10):
            k1 = (v, acceleration(q, v, tau))
            k2 = (v + h / 2 * k1[1], acceleration(q + h / 2 * k1[0], v + h / 2 * k1[1], tau))
            k3 = (v + h / 2 * k2[1], acceleration(q + h / 2 * k2[0], v + h / 2 * k2[1], tau))
            k4 = (v + h * k3[1], acceleration(q + h * k3[0], v + h * k3[1], tau))
            q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        record.add(q, v, tau)
    return record.run()


def test_on_pinforces_own_plant_the_estimate_is_the_applied_force_behind_its_lag(fr3: Robot) -> None:
    """At rest, r → τ_ext geometrically (ṙ = K_O (τ_ext − r), K_O = 50/s): barely begun after 10 ms
    (e^{-0.5} of |F| left), within 1e-5 |F| after 0.6 s. Swinging, F̂ lags F (up to 0.11 N here), and
    it is the true force through that lag, F̃, within 2e-5 |F| after 0.2 s (measured 2.7e-5 N; in the
    first 0.2 s, while the arm starts, 3.8e-4 N)."""
    still = run_pinocchio(fr3, MomentumObserver(fr3, params()), F, at_rest, 600)
    assert still.error(F)[9] > 0.5 * np.linalg.norm(F)
    assert still.error(F)[-1] < 1e-5 * np.linalg.norm(F)
    moving = run_pinocchio(fr3, MomentumObserver(fr3, params()), F, swinging, 600)
    assert np.max(moving.model_error()[200:]) < 2e-5 * np.linalg.norm(F)
    assert np.max(moving.error(F)[200:]) < 0.05 * np.linalg.norm(F)


def test_without_contact_a_moving_arm_reads_no_force(fr3: Robot) -> None:
    """The observer's model terms (momentum, Cᵀq̇, G) cancel the arm's own dynamics: swinging at up to
    0.63 rad/s without contact, |F̂| stays below 1 mN (measured 0.36 mN) on a 15 kg arm."""
    run = run_pinocchio(fr3, MomentumObserver(fr3, params()), np.zeros(3), swinging, 600)
    assert np.max(run.error(np.zeros(3))) < 1e-3


def test_a_wrench_contact_reads_the_force_and_no_moment(fr3: Robot) -> None:
    """contact = "wrench": a 6-D J; a pure force at the frame gives that force and a zero moment."""
    run = run_pinocchio(fr3, MomentumObserver(fr3, params(contact="wrench")), F, at_rest, 600)
    assert np.linalg.norm(run.last.force - F) < 1e-5 * np.linalg.norm(F)
    assert np.linalg.norm(run.last.moment) < 1e-5 * np.linalg.norm(F) * 0.1  # [N·m] on a 0.1 m lever


class MujocoFR3:
    """franky-sim's MuJoCo FR3 stepped as its server steps it: the joint torque τ applied as qfrc_applied
    and reported as τ_J, the fingers held at their opening by its PD, and the tool's force F on the
    environment applied to the arm as −F at link8's origin (``mj_applyFT``)."""

    def __init__(self, robot: Robot, friction: bool) -> None:
        import mujoco

        from pinforce.plants.franka.model import FINGERS, simulator_model

        self.mujoco, self.robot = mujoco, robot
        self.m = simulator_model()
        self.m.actuator_gainprm[:] = 0.0  # franky-sim drives every joint by qfrc_applied
        self.m.actuator_biasprm[:] = 0.0
        if not friction:
            self.m.dof_frictionloss[:] = 0.0
        self.d = mujoco.MjData(self.m)
        joints = [self.m.joint(f"fr3_joint{i}").id for i in range(1, 8)]
        fingers = [self.m.joint(name).id for name, _ in FINGERS]
        self.qa, self.va = self.m.jnt_qposadr[joints], self.m.jnt_dofadr[joints]
        self.fq, self.fv = self.m.jnt_qposadr[fingers], self.m.jnt_dofadr[fingers]
        self.opening = np.array([value for _, value in FINGERS])
        self.d.qpos[self.qa], self.d.qpos[self.fq] = Q0, self.opening
        mujoco.mj_forward(self.m, self.d)
        self.link7 = self.m.body("fr3_link7").id
        self.data = robot.model.createData()
        self.frame = robot.model.getFrameId("link8")

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.d.qpos[self.qa].copy(), self.d.qvel[self.va].copy()

    def step(self, tau: np.ndarray, force: np.ndarray) -> None:
        q, _ = self.state()
        self.d.qfrc_applied[:] = 0.0
        self.d.qfrc_applied[self.va] = tau
        self.d.qfrc_applied[self.fv] = (
            1000.0 * (self.opening - self.d.qpos[self.fq]) - 50.0 * self.d.qvel[self.fv]
        )
        pin.framesForwardKinematics(self.robot.model, self.data, q)
        point = self.data.oMf[self.frame].translation
        self.mujoco.mj_applyFT(self.m, self.d, -force, np.zeros(3), point, self.link7, self.d.qfrc_applied)
        self.mujoco.mj_step(self.m, self.d)


def run_mujoco(robot: Robot, sim: MujocoFR3, observer: MomentumObserver, ref: Reference, steps: int) -> Run:
    """libfranka's joint impedance (FR3_KP, FR3_KD) plus pinforce's gravity tracks ``ref``."""
    data = robot.model.createData()
    Kp, Kd = np.array(FR3_KP), np.array(FR3_KD)
    q, v = sim.state()
    observer.start(q, v)
    record = Recorder(observer, F, q)
    for k in range(steps):
        q_ref, v_ref = ref(k * PERIOD)
        tau = pin.computeGeneralizedGravity(robot.model, data, q) + Kp * (q_ref - q) + Kd * (v_ref - v)
        sim.step(tau, F)
        q, v = sim.state()
        record.add(q, v, tau)
    return record.run()


def simulator_params(robot: Robot, sim: MujocoFR3, **overrides: object) -> Params:
    from pinforce.plants.franka.model import drive_losses

    return params(**{**drive_losses(robot.model, sim.m), **overrides})


def test_on_the_simulators_mujoco_arm_with_its_drive_losses(fr3: Robot) -> None:
    """The MJCF's armature and damping in the observer (dry friction off): at rest within 1e-4 |F| (the
    MJCF's six digits); swinging, within 2 % of |F| of the lagged truth F̃ (measured 0.065 N: MuJoCo's
    implicit damping against the observer's mean q̇); without the armature in the observer, off by
    more than 15 % (measured 1.2 N)."""
    sim = MujocoFR3(fr3, friction=False)
    still = run_mujoco(fr3, sim, MomentumObserver(fr3, simulator_params(fr3, sim)), at_rest, 600)
    assert still.error(F)[-1] < 1e-4 * np.linalg.norm(F)
    sim = MujocoFR3(fr3, friction=False)
    moving = run_mujoco(fr3, sim, MomentumObserver(fr3, simulator_params(fr3, sim)), swinging, 1000)
    assert np.max(moving.model_error()[200:]) < 0.02 * np.linalg.norm(F)
    sim = MujocoFR3(fr3, friction=False)
    blind = run_mujoco(
        fr3, sim, MomentumObserver(fr3, simulator_params(fr3, sim, armature=[])), swinging, 1000
    )
    assert np.max(blind.model_error()[200:]) > 0.15 * np.linalg.norm(F)


def test_dry_friction_is_read_while_sliding_and_bounds_the_error_at_rest(fr3: Robot) -> None:
    """With the MJCF's frictionloss (0.25–1.14 N·m): sliding one way, the Coulomb model holds and the
    estimate is within 1 % of |F| (measured 0.023 N); at rest, friction takes up to f_c per joint that
    no torque shows, so the error is within |(Jᵀ)⁺ f_c| ≤ σ_max((Jᵀ)⁺) |f_c| [N], and not zero
    (measured 1.6 N of 5.5 N)."""
    sim = MujocoFR3(fr3, friction=True)
    sliding_run = run_mujoco(fr3, sim, MomentumObserver(fr3, simulator_params(fr3, sim)), sliding, 1000)
    assert np.max(sliding_run.error(F)[200:]) < 0.01 * np.linalg.norm(F)
    sim = MujocoFR3(fr3, friction=True)
    observer = MomentumObserver(fr3, simulator_params(fr3, sim))
    still = run_mujoco(fr3, sim, observer, at_rest, 600)
    q, _ = sim.state()
    J = pin.computeFrameJacobian(
        fr3.model, fr3.model.createData(), q, observer.frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    bound = np.linalg.norm(np.linalg.pinv(J[:3].T), 2) * np.linalg.norm(observer.coulomb)
    assert 0.1 * np.linalg.norm(F) < still.error(F)[-1] < bound
