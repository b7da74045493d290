"""benchmarks/bench_plants.py measures what it says: a bare mj_step of the arm's checked MuJoCo model
held at gravity compensation (the arm stays put, so the steps are the arm's and not a fall), a
plant's step through the seam (started once, stepped as asked, closed), a plant that cannot be
built for an arm said and not timed, and the ratios; no timing is asserted."""

from __future__ import annotations

from collections.abc import Iterator
from types import ModuleType

import mujoco
import numpy as np
import pytest

from helpers import benchmarks_importable
from pinforce.errors import PinforceError
from pinforce.plants.base import PLANTS, Measurement, Plant


@pytest.fixture(scope="module")
def bench() -> Iterator[ModuleType]:
    """The script as a module, benchmarks/ on sys.path meanwhile (it imports bench_step's timers)."""
    with benchmarks_importable():
        import bench_plants

        yield bench_plants


@pytest.fixture(scope="module")
def planar3(bench: ModuleType):
    return bench.build_case("planar3")


@pytest.mark.parametrize("arm", ["planar3", "ur5"])
def test_gravity_compensation_holds_the_arm_in_mujoco(bench: ModuleType, arm: str) -> None:
    """U = g(q0) from Pinocchio is what MuJoCo needs to hold the arm at rest: after 200 RK4 steps
    it has not moved beyond rounding (it would fall by centimetres without it)."""
    case = bench.build_case(arm)
    timer = bench.mj_step_timer(case, "RK4", 200)
    assert timer() > 0.0
    model, data = case.arm.model, mujoco.MjData(case.arm.model)
    data.qpos[case.arm.qpos] = case.setup.q0
    data.qfrc_applied[case.arm.dof] = bench.held_torque(case)
    for _ in range(200):
        mujoco.mj_step(model, data)
    assert data.ncon == 0
    assert np.abs(data.qpos[case.arm.qpos] - case.setup.q0).max() < 1e-9
    data.qfrc_applied[:] = 0.0
    for _ in range(200):
        mujoco.mj_step(model, data)
    assert np.abs(data.qpos[case.arm.qpos] - case.setup.q0).max() > 1e-4  # unheld, it falls


class CountingPlant(Plant):
    """A plant that steps the case's MuJoCo model and counts what it is asked."""

    title = "counting"

    def __init__(self, case) -> None:
        self.case, self.data = case, mujoco.MjData(case.arm.model)
        self.calls = {"start": 0, "step": 0, "close": 0}

    def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
        self.calls["start"] += 1
        self.data.qpos[self.case.arm.qpos] = q0
        return Measurement(0.0, q0.copy(), v0.copy())

    def step(self, U: np.ndarray, period: float) -> Measurement:
        self.calls["step"] += 1
        self.data.qfrc_applied[self.case.arm.dof] = U
        mujoco.mj_step(self.case.arm.model, self.data)
        return Measurement(self.data.time, self.data.qpos.copy(), self.data.qvel.copy())

    def close(self) -> None:
        self.calls["close"] += 1


def test_a_plant_is_timed_through_the_seam(bench: ModuleType, planar3) -> None:
    made: list[CountingPlant] = []

    def make(case) -> Plant:
        made.append(CountingPlant(case))
        return made[-1]

    timer = bench.plant_step_timer(make, planar3, 30)
    assert timer() > 0.0 and timer() > 0.0
    assert [p.calls for p in made] == [{"start": 1, "step": 30, "close": 1}] * 2


def test_the_plants_registered_are_the_plants_timed(bench: ModuleType) -> None:
    assert set(bench.plant_factories()) == {f"{name}_plant" for name in PLANTS.names()}


def test_the_costs_and_their_ratios(bench: ModuleType, planar3, monkeypatch: pytest.MonkeyPatch) -> None:
    def refused(case) -> Plant:
        raise PinforceError("the broken plant cannot be built here")

    factories = {"counting_plant": CountingPlant, "broken_plant": refused}
    monkeypatch.setattr(bench, "plant_factories", lambda: factories)
    row = bench.plant_costs(1, 10, 0.005, {"planar3": planar3})["planar3"]
    for kind in ("mj_rk4", "mj_euler", "mj_implicitfast", "pinforce_rk4", "pinforce_euler", "counting_plant"):
        assert row[f"{kind}_step_us"] > 0.0, kind
    assert row["n"] == 3 and row["law_us"] > 0.0 and row["plants_timed"] == ["counting_plant"]
    assert row["mj_rk4_per_pinforce_rk4"] == pytest.approx(
        row["mj_rk4_step_us"] / row["pinforce_rk4_step_us"]
    )
    assert row["counting_plant_per_mj_step"] == pytest.approx(
        row["counting_plant_step_us"] / row["mj_rk4_step_us"]
    )
    lines = bench.format_lines({"planar3": row})
    assert any(line.startswith("planar3") for line in lines)
    assert any("counting_plant" in line and "a bare mj_step" in line for line in lines)
    assert row["plants_refused"] == {"broken_plant": "the broken plant cannot be built here"}
    assert "broken_plant_step_us" not in row
    assert any("broken_plant: not built for planar3: the broken plant" in line for line in lines)
