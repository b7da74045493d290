"""The plant seam's interface: plants register like the other kinds, and a plant says what it is."""

from __future__ import annotations

import numpy as np
import pytest

from pinforce.errors import ScenarioError
from pinforce.plants.base import PLANTS, Measurement, Plant


class Still(Plant):
    """A plant that never moves."""

    title = "still"

    @classmethod
    def from_params(cls, params, context):  # type: ignore[no-untyped-def]
        return cls()

    def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
        self.q, self.v = q0, v0
        return Measurement(0.0, q0, v0)

    def step(self, U: np.ndarray, period: float) -> Measurement:
        return Measurement(period, self.q, self.v)


def test_the_registry_holds_pinforce_s_own_plant_and_mujoco_s() -> None:
    assert {"pinforce", "mujoco"} <= set(PLANTS.names())
    assert PLANTS.get("pinforce").type_name == "pinforce"


def test_a_plant_that_cannot_step_is_refused_naming_what_it_lacks() -> None:
    class Half(Plant):
        title = "half a plant"

        @classmethod
        def from_params(cls, params, context):  # type: ignore[no-untyped-def]
            return cls()

        def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
            return Measurement(0.0, q0, v0)

    with pytest.raises(ScenarioError, match=r"plant type 'half' \(Half\) does not define step"):
        PLANTS.add("half", Half)
    assert "half" not in PLANTS.names()


def test_a_plant_s_summary_and_integrator_default_to_nothing_more_than_its_name() -> None:
    Still.type_name = "still"
    plant = Still()
    assert (plant.integrator, plant.describe()) == ("still", {})
    assert plant.start(np.zeros(2), np.zeros(2)).F is None  # no force measured unless a plant says
