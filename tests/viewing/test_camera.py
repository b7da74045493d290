"""The camera frames the arm and its task obliquely: never edge on to the task's plane, all in view."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinforce.viewing import camera


def _circle(centre: list[float], normal: list[float], radius: float = 0.15) -> np.ndarray:
    """96 points (96, 3) [m] of a circle about ``centre`` in the plane of ``normal``."""
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    u = np.cross(n, [0.0, 0.0, 1.0] if abs(n[2]) < 0.9 else [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    s = np.linspace(0.0, 2 * np.pi, 96)
    return np.asarray(centre) + radius * (np.outer(np.cos(s), u) + np.outer(np.sin(s), w))


CASES = {  # a table in front of the arm, one beside it (the Kinova's), a wall facing x, one facing y
    "table along x": ([0.45, 0.11, 0.15], [0.0, 0.0, 1.0]),
    "table along -y": ([0.0, -0.5, 0.15], [0.0, 0.0, 1.0]),
    "wall facing x": ([0.6, 0.0, 0.5], [1.0, 0.0, 0.0]),
    "wall facing y": ([0.0, 0.6, 0.5], [0.0, 1.0, 0.0]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_view_meets_the_task_plane_at_the_tilt_from_its_normal(case: str) -> None:
    """Before issue 21 a 3-D task was seen along the world y axis: edge on to a wall facing x."""
    centre, normal = CASES[case]
    task = _circle(centre, normal)
    n = camera.task_normal(task)
    np.testing.assert_allclose(abs(n @ normal), 1.0, rtol=1e-9)  # the path's own plane
    d = camera.view_direction(task, n, np.zeros(3))
    assert math.isclose(float(np.linalg.norm(d)), 1.0, rel_tol=1e-12)
    assert math.isclose(math.acos(abs(float(d @ n))), camera.TILT, rel_tol=1e-9)
    if abs(normal[2]) > 0.5:
        assert d[2] > 0.0  # a table is seen from above
    else:
        assert d @ (np.asarray(centre) - np.zeros(3)) < 0.0  # a wall from the arm's side


def test_a_flat_surface_gives_the_normal_and_a_line_gives_up() -> None:
    triangle = np.array([[0.0, 0.0, 0.2], [1.0, 0.0, 0.2], [0.0, 1.0, 0.3]])
    expected = np.cross(triangle[1] - triangle[0], triangle[2] - triangle[0])
    np.testing.assert_allclose(
        camera.task_normal(_circle([0, 0, 0], [1, 0, 0]), triangle), expected / np.linalg.norm(expected)
    )
    line = np.outer(np.linspace(0.0, 1.0, 20), [1.0, 2.0, 0.5])
    np.testing.assert_array_equal(camera.task_normal(line), camera.UP)


def test_every_point_is_in_view_and_one_at_its_edge() -> None:
    rng = np.random.default_rng(21)
    points = rng.uniform(-0.5, 1.0, size=(200, 3))
    d = camera.view_direction(points, np.array([0.0, 0.0, 1.0]), np.zeros(3))
    target, offset = camera.framing(points, d)
    np.testing.assert_allclose(target, (points.min(0) + points.max(0)) / 2, rtol=1e-12)
    eye = target + offset
    right = np.cross(camera.UP, d)
    right /= np.linalg.norm(right)
    up = np.cross(d, right)
    rel = points - eye
    depth = -(rel @ d)
    tan_v = math.tan(math.radians(camera.FOV_DEG) / 2)
    in_view = np.maximum(np.abs(rel @ up) / tan_v, np.abs(rel @ right) / (camera.ASPECT * tan_v)) / depth
    assert in_view.max() <= 1.0  # inside the frustum
    assert in_view.max() >= 0.7  # and not lost in it: MARGIN 1.15 leaves the farthest point near its edge
