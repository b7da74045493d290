"""Benchmark of the plants (issue 23, point 5): a step of MuJoCo against a step of pinforce.

On the shipped scenarios of planar3 (paper), UR5 (ur5_table) and Panda (panda_table), measured
interleaved in one run (bench_step's :func:`interleaved_medians`), per step of dt:

- a bare ``mujoco.mj_step`` of the arm's MuJoCo model (:func:`pinforce.plants.mujoco_build.arm_model`,
  the model the MuJoCo plant simulates), with MuJoCo's RK4, semi-implicit Euler and implicit-fast
  integrators, the joint torques held at gravity compensation;
- one step of pinforce's own plant as :func:`pinforce.simulate` takes it, RK4 and Euler (the law,
  the environment, Pinocchio's ABA, the integrator and the recorder: bench_step's ``step_timer``);
- the law alone (the arm's kinematics at the state and the controller's command), which a
  sampled driver adds to any plant's step;
- and, for each plant type registered (:func:`plant_factories`: pinforce's own and the MuJoCo
  plant once they exist), one ``plant.step(U, dt)`` with U held, through the plant seam
  (:class:`pinforce.plants.base.Plant`), the plant built from the same scenario.

The ratios are the point: ``mj_rk4_per_pinforce_rk4`` is MuJoCo's bare RK4 step over pinforce's
closed-loop RK4 step; ``<plant>_per_mj_step`` and ``<plant>_per_pinforce_rk4`` put each plant's
step against both. Absolute times move with the machine's load. bench_step.py calls
:func:`plant_costs` and writes its keys under ``plants`` in ``--json``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

import pinforce
from pinforce.errors import PinforceError
from pinforce.plants.base import PLANTS, Plant
from pinforce.plants.mujoco_build import MujocoArm, arm_model

SCENARIOS = Path(__file__).resolve().parents[1] / "examples" / "scenarios"
CASES = {"planar3": "paper.toml", "ur5": "ur5_table.toml", "panda": "panda_table.toml"}  # arm: scenario
INTEGRATORS = ("RK4", "EULER", "IMPLICITFAST")  # MuJoCo's, by mujoco.mjtIntegrator name

Timer = Callable[[], float]


class Case(NamedTuple):
    """One arm's scenario, built: what every timer of the arm shares."""

    name: str
    path: Path  # the scenario file
    setup: pinforce.Setup
    arm: MujocoArm
    dt: float  # [s]


PlantFactory = Callable[[Case], Plant]


def plant_factories() -> dict[str, PlantFactory]:
    """The plants to time through the seam, by name (``<type>_plant``): each builds a fresh plant of
    a case, as ``pinforce run`` builds it, from the case's scenario with ``plant.type`` set.

    Every plant type registered with :data:`pinforce.plants.base.PLANTS` is timed (pinforce's own,
    the MuJoCo plant, a plug-in's); a build of pinforce with no plant registered times none, and
    the table says so. A plant joins by registering itself: nothing here names one.
    """
    return {f"{name}_plant": _factory(name) for name in PLANTS.names()}


def _factory(plant_type: str) -> PlantFactory:
    def make(case: Case) -> Plant:
        setup = pinforce.build(pinforce.load_scenario(case.path, overrides={"plant.type": plant_type}))
        plant = getattr(setup, "plant", None)
        if not isinstance(plant, Plant):
            raise RuntimeError(f"the scenario {case.path} with plant.type = {plant_type!r} built no plant")
        return plant

    return make


def build_case(name: str, scenario: Path | None = None) -> Case:
    """The arm's shipped scenario, built, and its MuJoCo model."""
    path = scenario or SCENARIOS / CASES[name]
    setup = pinforce.build(pinforce.load_scenario(path))
    return Case(name, path, setup, arm_model(setup.robot), setup.scenario.simulation.dt)


def held_torque(case: Case) -> np.ndarray:
    """Gravity compensation at the start, g(q0) (n,) [N·m]: the arm then stays near q0."""
    return np.asarray(case.setup.robot.gravity(case.setup.q0), dtype=float)


def mj_step_timer(case: Case, integrator: str, steps: int) -> Timer:
    """Time [s] of one bare ``mujoco.mj_step`` at dt with MuJoCo's ``integrator``, averaged over
    ``steps`` steps from q0 at rest, U = g(q0) held in ``qfrc_applied``."""
    import mujoco

    arm = case.arm
    model = arm.model
    model.opt.timestep = case.dt
    data = mujoco.MjData(model)
    U = held_torque(case)
    kind = int(getattr(mujoco.mjtIntegrator, f"mjINT_{integrator}"))
    step = mujoco.mj_step

    def once() -> float:
        model.opt.integrator = kind
        mujoco.mj_resetData(model, data)
        data.qpos[arm.qpos] = case.setup.q0
        data.qfrc_applied[arm.dof] = U
        start = time.perf_counter()
        for _ in range(steps):
            step(model, data)
        elapsed = time.perf_counter() - start
        if not np.all(np.isfinite(data.qpos)):
            raise RuntimeError(f"mj_step {integrator} on {case.name} diverged")
        return elapsed / steps

    return once


def law_timer(case: Case, calls: int) -> Timer:
    """Time [s] of the law at one state: the arm's kinematics (``robot.update``) and the command."""
    loop, q0 = case.setup.loop, case.setup.q0
    v0 = np.zeros(loop.robot.n)
    ref = loop.trajectory.sample(0.0)
    update, law = loop.robot.update, loop.controller.compute

    def once() -> float:
        start = time.perf_counter()
        for _ in range(calls):
            law(update(q0, v0), ref)
        return (time.perf_counter() - start) / calls

    return once


def plant_step_timer(make: PlantFactory, case: Case, steps: int) -> Timer:
    """Time [s] of one ``plant.step(U, dt)`` of a fresh plant, U = g(q0) held, averaged over ``steps``."""
    U, q0 = held_torque(case), case.setup.q0

    def once() -> float:
        plant = make(case)
        try:
            plant.start(q0, np.zeros(len(U)))
            start = time.perf_counter()
            for _ in range(steps):
                plant.step(U, case.dt)
            return (time.perf_counter() - start) / steps
        finally:
            plant.close()

    return once


def plant_costs(
    repeats: int, steps: int, step_duration: float, cases: dict[str, Case] | None = None
) -> dict[str, Any]:
    """Per arm, the medians [µs] and ratios of the module docstring, measured interleaved."""
    from bench_step import interleaved_medians, step_timer

    cases = cases if cases is not None else {name: build_case(name) for name in CASES}
    factories = plant_factories()
    out: dict[str, Any] = {}
    for name, case in cases.items():
        setup = case.setup
        timers = {f"mj_{kind.lower()}": mj_step_timer(case, kind, steps) for kind in INTEGRATORS}
        for integrator, duration in (("rk4", step_duration / 2), ("euler", step_duration)):
            timers[f"pinforce_{integrator}"] = step_timer(
                setup.loop, setup.q0, setup.lyapunov, integrator, case.dt, duration
            )
        timers["law"] = law_timer(case, max(steps // 4, 1))
        refused: dict[str, str] = {}
        for plant, make in factories.items():
            try:
                make(case).close()  # a plant that cannot be built for this arm is said, not timed
            except PinforceError as exc:
                refused[plant] = str(exc)
            else:
                timers[plant] = plant_step_timer(make, case, steps)
        medians = interleaved_medians(timers, repeats)
        row: dict[str, Any] = {"n": setup.robot.n, "dt_s": case.dt, "scenario": setup.scenario.name}
        row.update({f"{key}_step_us" if key != "law" else "law_us": 1e6 * t for key, t in medians.items()})
        row["mj_rk4_per_pinforce_rk4"] = medians["mj_rk4"] / medians["pinforce_rk4"]
        row["mj_euler_per_pinforce_euler"] = medians["mj_euler"] / medians["pinforce_euler"]
        row["mj_rk4_plus_law_per_pinforce_rk4"] = (medians["mj_rk4"] + medians["law"]) / medians[
            "pinforce_rk4"
        ]
        timed = sorted(plant for plant in factories if plant not in refused)
        for plant in timed:
            row[f"{plant}_per_mj_step"] = medians[plant] / medians["mj_rk4"]
            row[f"{plant}_per_pinforce_rk4"] = medians[plant] / medians["pinforce_rk4"]
        row["plants_timed"] = timed
        row["plants_refused"] = refused
        out[name] = row
    return out


def format_lines(plants: dict[str, Any]) -> list[str]:
    """The plants' table for bench_step's report."""
    lines = [
        "",
        "plants, per step of dt [us] (U held at g(q0); pinforce: simulate's closed-loop step):",
        f"{'robot':<8} {'n':>2} {'mj rk4':>8} {'mj euler':>9} {'mj implfast':>12} {'pinforce rk4':>13} "
        f"{'pinforce euler':>15} {'law':>7} {'mj rk4/pf rk4':>14}",
    ]
    for name, r in plants.items():
        lines.append(
            f"{name:<8} {r['n']:>2} {r['mj_rk4_step_us']:>8.2f} {r['mj_euler_step_us']:>9.2f} "
            f"{r['mj_implicitfast_step_us']:>12.2f} {r['pinforce_rk4_step_us']:>13.2f} "
            f"{r['pinforce_euler_step_us']:>15.2f} {r['law_us']:>7.2f} {r['mj_rk4_per_pinforce_rk4']:>14.3f}"
        )
        for plant in r["plants_timed"]:
            lines.append(
                f"{'':<8} {plant}: {r[f'{plant}_step_us']:.2f} us per step, "
                f"{r[f'{plant}_per_mj_step']:.2f}x a bare mj_step (RK4), "
                f"{r[f'{plant}_per_pinforce_rk4']:.2f}x pinforce's RK4 step"
            )
        for plant, why in r.get("plants_refused", {}).items():
            lines.append(f"{'':<8} {plant}: not built for {name}: {why}")
    if plants and not any(r["plants_timed"] or r.get("plants_refused") for r in plants.values()):
        lines.append(
            "no plant type is registered here yet (pinforce's own, the MuJoCo plant): bare mj_step only"
        )
    return lines
