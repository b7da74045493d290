"""Robot files of installed packages: ``[robot] urdf = "package://PKG/PATH"``.

A scenario names the URDF the way a URDF names its meshes, so that it holds no
machine's path and no copy of the model: the FR3 of the simulator franky-sim is
``package://franky_sim/assets/fr3_clean.urdf``, and a real robot's description is
``package://franka_description/PATH`` once that package is installed. PKG is looked
up, first found wins:

1. an importable Python package named PKG (``pip install``-ed; found, not imported);
2. a ROS 2 package on the ament index: ``PREFIX/share/PKG`` for PREFIX on ``$AMENT_PREFIX_PATH``;
3. a ROS 1 package on ``$ROS_PACKAGE_PATH``: a folder of the path named PKG, or a folder PKG in one.

The folder that holds PKG is the package dir that the URDF's own ``package://PKG/``
mesh URIs resolve against (:func:`pinforce.robot.sources.find_package_dirs` finds it
from the file's place).
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path, PurePosixPath

from pinforce.errors import PinforceError

PACKAGE = "package://"
_ROS_PATHS = ("AMENT_PREFIX_PATH", "ROS_PACKAGE_PATH")


def _python_package(name: str) -> Path | None:
    """The folder of the importable top-level package ``name``, without importing it."""
    if not name.isidentifier():
        return None
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    locations = list(spec.submodule_search_locations or []) if spec is not None else []
    return Path(locations[0]) if locations else None


def _ros_package(name: str) -> Path | None:
    """The folder of ROS package ``name`` on the ament index or ``$ROS_PACKAGE_PATH``."""
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        marker = Path(prefix) / "share" / "ament_index" / "resource_index" / "packages" / name
        if marker.is_file() and (Path(prefix) / "share" / name).is_dir():
            return Path(prefix) / "share" / name
    for root in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
        for folder in (Path(root), Path(root) / name):
            if folder.name == name and (folder / "package.xml").is_file():
                return folder
    return None


def package_folder(name: str) -> Path | None:
    """The installed package ``name``'s folder (Python first, then ROS), or None."""
    return _python_package(name) or _ros_package(name)


def package_file(uri: str) -> Path:
    """The file ``package://PKG/PATH`` names, resolved; a one-line :class:`PinforceError` saying
    what is missing when PKG is not installed or has no such file."""
    rest = uri[len(PACKAGE) :] if uri.startswith(PACKAGE) else uri
    name, _, relative = rest.partition("/")
    parts = PurePosixPath(relative).parts
    if not name or not relative or PurePosixPath(relative).is_absolute() or ".." in parts:
        raise PinforceError(
            f"'{uri}' is not of the form package://PKG/PATH with PATH inside the package, "
            "e.g. 'package://franky_sim/assets/fr3_clean.urdf'"
        )
    folder = package_folder(name)
    if folder is None:
        raise PinforceError(
            f"'{uri}': no package '{name}' is installed, neither a Python package nor a ROS package on "
            f"{' or '.join('$' + v for v in _ROS_PATHS)}; install the package that provides it "
            "(franky_sim: pip install 'pinforce[franka]'), or give the URDF's path"
        )
    path = folder.joinpath(*parts)
    if not path.is_file():
        raise PinforceError(f"'{uri}': the installed package '{name}' ({folder}) has no file {relative}")
    return path.resolve()
