"""MJCF files (MuJoCo scenes): the arm Pinocchio reads from one, checked equal to MuJoCo's reading.

A user who has a MuJoCo scene gives it as ``[robot] mjcf = "scene.xml"``. MuJoCo compiles the file
first (:func:`mujoco_model`), so that what MuJoCo cannot read (a missing mesh, a bad attribute) is
refused in MuJoCo's own words, in one line, its output kept off the terminal. Pinocchio then
reads the same file (``pin.buildModelFromMJCF``), and the two readings are compared body by body
(:func:`pinforce.plants.mujoco_model.check_same_model`: masses, inertias, joint axes and limits,
to 1e-9): the law's model is the arm the MuJoCo plant simulates, or the scene is refused.

The scene's bodies with joints are the arm, hinges and slides only (an object on a free joint is
not part of the arm, and is refused); its geoms fixed to the world are the environment, which
:func:`scene_geoms` lists for the MuJoCo plant.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pinocchio as pin

from pinforce.errors import MJCFError, PinforceError
from pinforce.plants.mujoco_model import check_same_model
from pinforce.robot.sources import RobotSource
from pinforce.robot.urdf import quiet_stderr

__all__ = ["mjcf_source", "model_from_mjcf", "mujoco_model", "mujoco_quiet", "one_line", "scene_geoms"]


def mujoco_model(path: str | Path) -> Any:
    """MuJoCo's compiled model (``mujoco.MjModel``) of an MJCF file; :class:`MJCFError` naming the
    file and MuJoCo's reason, on one line, if MuJoCo cannot compile it."""
    import mujoco

    path = Path(path)
    if not path.is_file():
        raise MJCFError(f"MJCF file not found: {path}; give the path of an existing MuJoCo .xml scene")
    try:
        with mujoco_quiet():
            return mujoco.MjModel.from_xml_path(str(path))
    except Exception as exc:
        raise MJCFError(f"MuJoCo cannot read MJCF {path}: {one_line(exc)}") from None


def mjcf_source(path: str | Path, locked_joints: Sequence[tuple[str, float]] = ()) -> RobotSource:
    """The source of the arm of a MuJoCo scene: ``Robot.from_source(mjcf_source(path), "tip")``."""
    return RobotSource("", locked_joints=tuple(locked_joints), mjcf=str(Path(path).resolve()))


@contextmanager
def mujoco_quiet() -> Iterator[list[str]]:
    """MuJoCo kept off the terminal and out of the folder meanwhile: what it writes to file
    descriptor 2 goes nowhere, and its warnings (which it would print and append to a
    MUJOCO_LOG.TXT in the working folder) are collected in the list given, in order."""
    import mujoco

    warnings: list[str] = []
    before = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(warnings.append)
    try:
        with quiet_stderr():
            yield warnings
    finally:
        mujoco.set_mju_user_warning(before)


def model_from_mjcf(path: str | Path, mj_model: Any | None = None) -> pin.Model:
    """Pinocchio's model of an MJCF file, checked against MuJoCo's (``mj_model``, compiled here if
    not given): :class:`MJCFError` of one line if Pinocchio cannot read the file, if the scene
    moves anything but hinges and slides, or if the two readings differ (naming the body)."""
    path = Path(path)
    mj = mujoco_model(path) if mj_model is None else mj_model
    try:
        with quiet_stderr():
            model = pin.buildModelFromMJCF(str(path))
    except Exception as exc:
        raise MJCFError(f"Pinocchio cannot read MJCF {path}: {one_line(exc)}") from None
    try:
        check_same_model(model, mj)
    except PinforceError as exc:
        hint = next((h for word, h in _HINTS.items() if word in str(exc)), "")
        raise MJCFError(f"MJCF {path}: {exc}{hint}") from None
    return model


_HINTS = {  # what a difference most likely comes from, by a word of its line
    "mass": "; Pinocchio reads each body's <inertial> only: give every body of the arm one",
    "inertia": "; Pinocchio reads each body's <inertial> only: give every body of the arm one",
    "gravity": "; Pinocchio keeps gravity (0, 0, -9.81) m/s²: leave <option gravity> at that",
}


def scene_geoms(mj_model: Any) -> list[str]:
    """The names of the scene's geoms fixed to the world (its environment: a table, a wall), in
    MuJoCo's order; an unnamed geom is listed as ``geom<id>``."""
    m = mj_model
    names = []
    for g in range(m.ngeom):
        body = int(m.geom_bodyid[g])
        while body and m.body_jntnum[body] == 0:  # a body welded to the world is part of it
            body = int(m.body_parentid[body])
        if body == 0:
            names.append(m.geom(g).name or f"geom{g}")
    return names


def one_line(exc: BaseException) -> str:
    """An exception's message on one line (MuJoCo's and Pinocchio's span several)."""
    return "; ".join(line.strip() for line in str(exc).splitlines() if line.strip()) or type(exc).__name__
