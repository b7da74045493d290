"""The environments as MuJoCo geometry: where each wall starts, and what has none."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import PAPER, ROOT, ulps
from pinforce.plants.mujoco_plant import MuJoCoPlant
from pinforce.plants.mujoco_scene import TOUCHING, MuJoCoModelError, Scene
from pinforce.plants.mujoco_walls import build_geometry
from pinforce.scenario.build import build
from pinforce.scenario.load import load_scenario


def _started(path, **overrides):  # type: ignore[no-untyped-def]
    setup = build(
        load_scenario(path, overrides={"plant.type": "mujoco", "simulation.duration": 0.01, **overrides})
    )
    plant = setup.plant
    assert isinstance(plant, MuJoCoPlant)
    plant.start(setup.q0, np.zeros(setup.robot.n))
    return setup, plant


def test_the_table_s_plate_starts_pushed_in_by_the_tool_s_depth() -> None:
    setup, plant = _started(ROOT / "examples" / "scenarios" / "ur5_table.toml")
    env = setup.environment
    depth = float(env.penetration(setup.robot.update(setup.q0, np.zeros(6)).X)[0])
    ((adr, axis),) = next(iter(plant.slides.values()))
    assert depth == pytest.approx(0.006, abs=1e-4)
    assert plant.data.qpos[adr] == pytest.approx(depth - TOUCHING, abs=1e-12)
    np.testing.assert_allclose(axis, -env.unit_normal, atol=ulps(env.unit_normal))
    assert plant.model.jnt_stiffness[plant.model.jnt_qposadr.tolist().index(adr)] == env.normal_stiffness
    plant.close()


def test_the_circular_wall_s_hub_starts_moved_by_the_depth_along_the_tool_s_normal() -> None:
    setup, plant = _started(PAPER)
    env = setup.environment
    X = setup.robot.update(setup.q0, np.zeros(3)).X
    depth = float(env.penetration(X[None])[0])
    assert depth == pytest.approx(0.05, abs=1e-3)
    joints = next(iter(plant.slides.values()))
    shift = sum(plant.data.qpos[adr] * axis for adr, axis in joints[:2])  # the hub's slides, in the world
    into = -env.normal(X)  # the normal points out of the solid, towards the centre
    np.testing.assert_allclose(shift[setup.robot.axes], (depth - TOUCHING) * into, atol=1e-9)
    plant.close()


def test_an_environment_without_geometry_or_hook_is_refused() -> None:
    setup = build(
        load_scenario(PAPER, overrides={"environment.type": "paper-model", "simulation.duration": 0.01})
    )
    scene = Scene(
        None,
        setup.robot,
        setup.q0,
        friction=0.0,
        tool_radius=0.002,
        contact="plate",
        plate_mass=0.01,
        timeconst=1e-3,
    )
    with pytest.raises(MuJoCoModelError, match="'paper-model'"):
        build_geometry(setup.environment, scene)
