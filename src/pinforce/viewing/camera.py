"""Where the viewer's camera stands: it frames the arm and its task from their bounding box, and looks at
the task's plane obliquely, never edge on.

The view direction d (unit, from the middle of the scene towards the camera):

- a 2-D task (p = 2): square on to the task plane, from a little above and aside (planar3 moves in
  the world x-z plane: the camera looks along +y);
- a 3-D task: at :data:`TILT` from the normal n of the task's plane (an environment's flat surface,
  else the plane that the desired path Xd spans, else the horizontal), from above a horizontal plane
  and from the arm's side of a vertical one, and from beyond the task as seen from the arm's base,
  turned :data:`TURN` about n, so that the arm stands behind its task rather than in front of it.

The distance is the smallest at which every point (the path, and every visual's origin over the run)
lies inside Meshcat's default camera's field of view (:data:`FOV_DEG` vertical, for a viewport of
:data:`ASPECT`), times :data:`MARGIN`. Imports no meshcat.
"""

from __future__ import annotations

import math

import numpy as np

TILT = math.radians(55.0)  # between the view direction and a 3-D task plane's normal
TURN = math.radians(75.0)  # about that normal, from straight beyond the task
FOV_DEG = 75.0  # Meshcat's default camera: its vertical field of view [deg]
ASPECT = 4.0 / 3.0  # width / height of the viewport framed for (800 x 600, a laptop's window)
MARGIN = 1.15  # beyond the tightest fit: the meshes reach past their visuals' origins
UP = np.array([0.0, 0.0, 1.0])  # the world's up, and the camera's


def _unit(v: np.ndarray) -> np.ndarray:
    return np.asarray(v, dtype=float) / float(np.linalg.norm(v))


def task_normal(task: np.ndarray, surface: np.ndarray | None = None) -> np.ndarray:
    """The normal (3,) of a 3-D task's plane: of the surface's first triangle (3, 3) [m] if given, else
    the direction in which the desired path (k, 3) [m] varies least if it spans a plane, else up."""
    if surface is not None:
        normal = np.cross(surface[1] - surface[0], surface[2] - surface[0])
        if np.linalg.norm(normal) > 1e-12:
            return _unit(normal)
    spread, axes = np.linalg.eigh(np.cov((task - task.mean(0)).T)) if len(task) > 2 else (np.zeros(3), None)
    if axes is None or spread[1] <= 1e-6 * max(spread[2], 1e-12):  # a point or a line: no plane
        return UP.copy()
    return _unit(axes[:, 0])


def view_direction(task: np.ndarray, normal: np.ndarray, base: np.ndarray) -> np.ndarray:
    """The unit direction (3,) from the task towards the camera, for a 3-D task of plane normal ``normal``
    done by an arm whose base is at ``base`` (3,) [m] (see the module)."""
    centre = (task.min(0) + task.max(0)) / 2
    n = _unit(normal)
    away = centre - base  # from the base to the task
    if abs(n @ UP) > 0.5:  # a table, a ceiling: from above
        n = n if n @ UP > 0 else -n
    elif n @ away > 0:  # a wall: from the arm's side
        n = -n
    beyond = away - (away @ n) * n
    if np.linalg.norm(beyond) < 1e-9:  # the base on the normal through the task: any side
        beyond = np.cross(n, UP if abs(n @ UP) < 0.9 else np.array([1.0, 0.0, 0.0]))
    beyond = _unit(beyond)
    side = np.cross(n, beyond)
    along = math.cos(TURN) * beyond + math.sin(TURN) * side
    return _unit(math.cos(TILT) * n + math.sin(TILT) * along)


def planar_direction(normal_axis: int, first_axis: int) -> np.ndarray:
    """A 2-D task's view direction (3,): square on to its plane, from a little above and aside."""
    d = np.zeros(3)
    d[normal_axis] = -1.0
    return _unit(d + 0.1 * UP + 0.1 * np.eye(3)[first_axis])


def framing(points: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The target (3,) [m], the middle of the points' bounding box, and the camera's offset (3,) [m] from
    it along ``direction``, far enough for every point (k, 3) to be in view (see the module)."""
    target = (points.min(0) + points.max(0)) / 2
    d = _unit(direction)
    right = np.cross(UP, d) if abs(d @ UP) < 0.999 else np.array([0.0, 1.0, 0.0])
    right = _unit(right)
    up = np.cross(d, right)
    rel = points - target
    depth, across, height = rel @ d, np.abs(rel @ right), np.abs(rel @ up)
    tan_v = math.tan(math.radians(FOV_DEG) / 2)
    needed = depth + np.maximum(height / tan_v, across / (ASPECT * tan_v))
    distance = MARGIN * max(float(needed.max()), 0.1)
    return target, distance * d
