"""Wall friction: regularised Coulomb, along the sliding velocity, never more than μ f_n, only dissipating."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import ulps
from pinforce.world.environments.contact import check_surface, friction_force, surface_keys
from pinforce.world.trajectories.base import Reference

MU = 0.3
REF = Reference(np.zeros(3), np.zeros(3), np.zeros(3))


def _walls(mu: float) -> dict[str, tuple[pinforce.Environment, np.ndarray, np.ndarray]]:
    """Each wall, a point 4 mm inside it, and its unit normal there (out of the solid)."""
    plane = pinforce.PlaneWall([0, 0, 0.1], [0, 0, 2.0], 1000.0, 200.0, damping=5.0, friction=mu)
    circle = pinforce.CircularWall([0, 0], 0.76, [100, 100], [20, 50], damping=5.0, friction=mu)
    n_circle = np.array([np.cos(1.1), np.sin(1.1)])
    return {
        "plane": (plane, np.array([0.4, 0.1, 0.096]), np.array([0.0, 0.0, 1.0])),
        "circle": (circle, 0.764 * n_circle, -n_circle),  # the solid is outside: its normal points in
    }


@pytest.mark.parametrize("name", ["plane", "circle"])
def test_sliding_adds_mu_times_the_normal_force_along_the_motion(name: str) -> None:
    (wall, X, n), (smooth, _, _) = _walls(MU)[name], _walls(0.0)[name]
    tangent = np.cross(n, [0.0, 1.0, 0.0]) if n.size == 3 else np.array([-n[1], n[0]])
    tangent /= np.linalg.norm(tangent)
    Xdot = 0.5 * tangent  # fast sliding: |v_t| = 50 v_s
    F, F0 = wall.compute_force(X, Xdot, REF), smooth.compute_force(X, Xdot, REF)
    normal_force = float(np.linalg.norm(F0))
    assert normal_force > 0.3
    np.testing.assert_allclose(F - F0, MU * normal_force * tangent, rtol=3e-4)  # 1/√(1 + (v_s/v)²)
    np.testing.assert_allclose(wall.compute_force(X, 0.0 * Xdot, REF), F0)  # no sliding, no friction


@pytest.mark.parametrize("name", ["plane", "circle"])
def test_friction_never_exceeds_mu_and_only_dissipates(name: str) -> None:
    (wall, X, n), (smooth, _, _) = _walls(MU)[name], _walls(0.0)[name]
    rng = np.random.default_rng(3)
    for Xdot in rng.normal(scale=0.05, size=(200, X.size)):
        F, F0 = wall.compute_force(X, Xdot, REF), smooth.compute_force(X, Xdot, REF)
        friction = F - F0
        assert abs(friction @ n) < 1e-12  # tangential
        assert np.linalg.norm(friction) <= MU * np.linalg.norm(F0) + 1e-12
        assert -F @ Xdot <= float(-F0 @ Xdot) + 1e-12  # the robot loses power to friction


def test_no_friction_without_contact() -> None:
    wall, X, n = _walls(MU)["plane"]
    np.testing.assert_array_equal(wall.compute_force(X + 0.01 * n, np.array([0.5, 0, 0]), REF), 0.0)


@pytest.mark.parametrize(
    ("friction", "slip", "pattern"),
    [(-0.1, 0.01, "friction coefficient must be >= 0"), (0.3, 0.0, "slip velocity must be > 0")],
)
def test_bad_friction_is_refused(friction: float, slip: float, pattern: str) -> None:
    with pytest.raises(pinforce.PinforceError, match=pattern):
        pinforce.PlaneWall([0, 0, 0], [0, 0, 1], 1.0, 0.0, friction=friction, slip_velocity=slip)
    with pytest.raises(pinforce.PinforceError, match=pattern):
        pinforce.CircularWall([0, 0], 0.76, 1.0, 0.0, friction=friction, slip_velocity=slip)


def test_friction_force_is_regularised_coulomb() -> None:
    n = np.array([0.0, 0.6, 0.8])
    rng = np.random.default_rng(12)
    for Xdot in rng.normal(scale=0.1, size=(50, 3)):
        F = friction_force(n, Xdot, 4.0, MU, 0.01)
        v_t = Xdot - (n @ Xdot) * n
        np.testing.assert_allclose(
            F, MU * 4.0 * v_t / np.sqrt(v_t @ v_t + 0.01**2), rtol=1e-14, atol=ulps(F, n=2)
        )
        assert abs(F @ n) <= ulps(np.linalg.norm(F))  # zero in exact arithmetic; |n| = 1
    fast = friction_force(n, np.array([100.0, 0.0, 0.0]), 4.0, MU, 0.01)
    assert np.linalg.norm(fast) == pytest.approx(MU * 4.0, rel=1e-8)  # |v_t| ≫ v_s: μ f_n
    assert not friction_force(n, 0.5 * n, 4.0, MU, 0.01).any()  # moving along the normal: no friction


def test_surface_keys_and_checks() -> None:
    keys = {k.name: k for k in surface_keys(depth=0.02)}
    assert list(keys) == ["depth", "damping", "friction", "slip_velocity"]
    assert keys["depth"].default == 0.02 and keys["slip_velocity"].exclusive
    assert check_surface(5, 0, 0.01) == (5.0, 0.0, 0.01)
    with pytest.raises(pinforce.PinforceError, match="damping must be >= 0, got -1"):
        check_surface(-1.0, 0.0, 0.01)
    with pytest.raises(pinforce.PinforceError, match="friction coefficient must be >= 0, got nan"):
        check_surface(0.0, float("nan"), 0.01)
