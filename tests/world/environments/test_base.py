"""What every environment has: a nominal stiffness Ke and its uncertainty ΔKe, and a drawable surface."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pinforce
from pinforce.world.environments import Surface


def test_stiffness_is_ke_plus_delta_ke_in_any_form() -> None:
    for Ke, dKe in ((100.0, 20.0), ([100.0, 100.0], [20.0, 20.0]), (np.diag([100.0, 100.0]), np.eye(2) * 20)):
        env = pinforce.PaperForceModel(Ke, dKe, 2)
        np.testing.assert_array_equal(env.Ke, 100.0 * np.eye(2))
        np.testing.assert_array_equal(env.delta_Ke, 20.0 * np.eye(2))
        np.testing.assert_array_equal(env.stiffness, 120.0 * np.eye(2))
    with pytest.raises(pinforce.InvalidGain, match=r"gain delta_Ke has shape \(3,\)"):
        pinforce.PaperForceModel(100.0, [1.0, 2.0, 3.0], 2)


def test_surface_survives_json() -> None:
    surface = Surface(np.array([[0.0, 0.1, 0.2], [1.0, 0.0, 0.2], [0.0, 1.0, 0.2]]), np.array([[0, 1, 2]]))
    back = Surface.from_json(json.loads(json.dumps(surface.to_json())))
    np.testing.assert_array_equal(back.vertices, surface.vertices)
    np.testing.assert_array_equal(back.faces, surface.faces)
    assert back.faces.dtype.kind == "i" and back.vertices.dtype == float


def test_every_registered_environment_is_listed() -> None:
    names = dict(pinforce.ENVIRONMENTS)
    assert names["wall"] is pinforce.CircularWall and names["plane"] is pinforce.PlaneWall
    assert names["paper-model"] is pinforce.PaperForceModel and names["none"] is pinforce.FreeSpace
    assert [name for name, cls in names.items() if not cls.passive] == ["paper-model", "paper-model-step"]


def test_stiffness_at_is_the_constant_stiffness_by_default() -> None:
    env = pinforce.PaperForceModel(100.0, [20.0, 50.0], 2)
    np.testing.assert_array_equal(env.stiffness_at(np.zeros(2), None), np.diag([120.0, 150.0]))
