"""Where a robot model comes from: its URDF file, the package dirs of its meshes, and
what pinforce changed (locked joints, added frames).

A URDF names its meshes ``package://PKG/sub/path.stl``; Pinocchio (and the viewer)
resolve them against *package dirs*, folders that contain a folder ``PKG``.
:func:`find_package_dirs` finds them for a URDF anywhere on disk, and
:func:`missing_meshes` says which meshes do not resolve.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

_PACKAGE = re.compile(r"package://([^/\"'\s]+)/")


@dataclass(frozen=True)
class AddedFrame:
    """An operational frame pinforce adds to a model: ``name`` fixed in frame ``parent`` at ``offset``."""

    name: str
    parent: str
    offset: tuple[float, float, float]  # [m], in the parent frame


@dataclass(frozen=True)
class RobotSource:
    """The files a robot model was built from, enough to rebuild it and its meshes.

    Attributes:
        urdf: absolute path of the URDF file ("" for a model read from an MJCF scene).
        package_dirs: folders that ``package://`` mesh URIs resolve against.
        example_robot_data: the example-robot-data name, or "" for a URDF given by path.
        locked_joints: (joint name, value [rad or m]) pairs removed from the model by
            ``pin.buildReducedModel`` (e.g. the Panda's fingers).
        added_frames: frames added to the model (e.g. the tip of the double pendulum).
        mjcf: absolute path of the MuJoCo scene (MJCF) the model was read from instead, or "".
    """

    urdf: str
    package_dirs: tuple[str, ...] = ()
    example_robot_data: str = ""
    locked_joints: tuple[tuple[str, float], ...] = ()
    added_frames: tuple[AddedFrame, ...] = ()
    mjcf: str = ""

    @property
    def file(self) -> str:
        """The model's file: the MJCF scene, or else the URDF."""
        return self.mjcf or self.urdf

    def describe(self) -> dict[str, Any]:
        """The keys a run's summary records so that a viewer can find the robot's meshes."""
        return {
            "robot_urdf": self.urdf,
            "robot_example_robot_data": self.example_robot_data,
            "robot_package_dirs": list(self.package_dirs),
            "robot_locked_joints": {name: value for name, value in self.locked_joints},
            "robot_added_frames": [
                {"name": f.name, "parent": f.parent, "offset_m": list(f.offset)} for f in self.added_frames
            ],
            "robot_missing_meshes": missing_meshes(Path(self.urdf), self.package_dirs) if self.urdf else [],
            "robot_mjcf": self.mjcf,
        }


def mesh_filenames(urdf: Path, text: str | None = None) -> list[str]:
    """The ``filename`` of every <mesh> of the URDF (its ``text`` if given, read already), as written."""
    try:
        root = ET.parse(urdf).getroot() if text is None else ET.fromstring(text)
    except (ET.ParseError, OSError):
        return []
    return [m.get("filename", "") for m in root.iter("mesh") if m.get("filename")]


def find_package_dirs(
    urdf: Path, extra: Sequence[str | Path] = (), text: str | None = None
) -> tuple[str, ...]:
    """Package dirs for the ``package://PKG/`` URIs of a URDF (of its ``text``, if read already).

    ``extra`` folders come first; then, for each package PKG, the nearest folder
    above the URDF that either is named PKG (its parent is the package dir) or
    contains a folder PKG. Returns absolute paths without duplicates.
    """
    urdf = Path(urdf).resolve()
    dirs: list[str] = [str(Path(d).expanduser().resolve()) for d in extra]
    packages = sorted({m.group(1) for f in mesh_filenames(urdf, text) for m in [_PACKAGE.match(f)] if m})
    for package in packages:
        for ancestor in urdf.parents:
            if ancestor.name == package:
                found = ancestor.parent
            elif (ancestor / package).is_dir():
                found = ancestor
            else:
                continue
            if str(found) not in dirs:
                dirs.append(str(found))
            break
    return tuple(dirs)


def resolve_mesh(filename: str, urdf: Path, package_dirs: Sequence[str]) -> Path | None:
    """The file a URDF mesh filename names, or None if it cannot be found."""
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        for d in package_dirs:
            if (Path(d) / rest).is_file():
                return Path(d) / rest
        return None
    path = Path(filename[len("file://") :] if filename.startswith("file://") else filename)
    path = path if path.is_absolute() else Path(urdf).parent / path
    return path if path.is_file() else None


def missing_meshes(urdf: Path, package_dirs: Sequence[str]) -> list[str]:
    """Mesh filenames of the URDF that resolve to no file (empty when every mesh is found)."""
    return [f for f in mesh_filenames(urdf) if resolve_mesh(f, urdf, package_dirs) is None]
