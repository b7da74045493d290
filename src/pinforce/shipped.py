"""What pinforce ships beside its code: the arms of ``robots/`` and the scenarios, sweeps,
plug-ins and scripts of ``examples/``, found by name whether pinforce runs from a checkout
or from an installed wheel.

An installed wheel holds them as package data, ``pinforce/data/robots`` and
``pinforce/data/examples`` (copied there at build time by the repository's ``setup.py``);
a checkout (or an editable install) reads the repository's own folders. Both keep the
repository's relative layout, so a scenario that names its URDF as
``../../robots/planar3/planar3.urdf`` resolves in either.

``pinforce run paper`` runs the shipped ``examples/scenarios/paper.toml``;
``pinforce examples DIR`` writes ``DIR/examples`` and ``DIR/robots`` to edit.
"""

from __future__ import annotations

from pathlib import Path

from pinforce.errors import PinforceError, ScenarioError, SweepError
from pinforce.files import atomic

FOLDERS = ("robots", "examples")  # the repository's folders that ship, at the same relative places
# the files of theirs that ship (setup.py copies the same); .xml: MuJoCo scenes (examples/mjcf)
SUFFIXES = (".md", ".py", ".toml", ".urdf", ".xml")
KINDS = {  # a kind of file run by name, and the folders under examples/ that hold it
    "scenario": ("scenarios", "plugins", "monitor", "mjcf"),
    "sweep": ("sweeps",),
}
_ERRORS: dict[str, type[PinforceError]] = {"scenario": ScenarioError, "sweep": SweepError}


def root() -> Path:
    """The folder that holds ``robots/`` and ``examples/``: the package's data, else the checkout's."""
    package = Path(__file__).resolve().parent
    for candidate in (package / "data", package.parents[1]):
        if all((candidate / f).is_dir() for f in FOLDERS):
            return candidate
    raise PinforceError(
        f"pinforce's shipped robots and examples are missing from {package / 'data'}; "
        "reinstall pinforce from its wheel or run it from a checkout"
    )


def robot_file(relative: str) -> Path:
    """A file of the shipped ``robots/`` folder, e.g. ``planar3/planar3.urdf``."""
    path = root() / "robots" / relative
    if not path.is_file():
        raise PinforceError(f"pinforce ships no robot file {relative} (looked in {path.parent})")
    return path


def names(kind: str = "scenario") -> dict[str, Path]:
    """The shipped files of a kind ("scenario" or "sweep") by name (file name without .toml)."""
    examples = root() / "examples"
    return {p.stem: p for folder in KINDS[kind] for p in sorted((examples / folder).glob("*.toml"))}


def find(given: str | Path, kind: str = "scenario") -> Path:
    """The file a command line names: a path that exists, as is; else a shipped file of that name.

    A bare name (no folder, no suffix) that is not shipped is refused naming the shipped ones;
    anything else is returned as given, for the loader's own "not found".
    """
    path = Path(given)
    if path.is_file() or path.suffix or len(path.parts) != 1:
        return path
    shipped = names(kind)
    if path.name in shipped:
        return shipped[path.name]
    raise _ERRORS[kind](
        f"'{given}' is neither a {kind} file nor a shipped {kind}; the shipped ones are: "
        f"{', '.join(sorted(shipped))} (or give a path to a .toml file)"
    )


def shipped_files() -> dict[Path, Path]:
    """Every shipped file: its path relative to :func:`root` (``examples/scenarios/paper.toml``) and
    where it is."""
    base = root()
    return {
        p.relative_to(base): p
        for folder in FOLDERS
        for p in sorted((base / folder).rglob("*"))
        if p.is_file() and p.suffix in SUFFIXES and "__pycache__" not in p.parts
    }


def write_examples(destination: str | Path) -> list[Path]:
    """Write ``robots/`` and ``examples/`` into ``destination``, each file atomically, and return the
    files written. A file that is already there is refused before anything is written."""
    destination = Path(destination)
    files = shipped_files()
    taken = [destination / r for r in files if (destination / r).exists()]
    if taken:
        raise PinforceError(
            f"{taken[0]} already exists ({len(taken)} of the {len(files)} example files do); "
            "give a new or empty folder"
        )
    written = []
    try:
        for relative, source in files.items():
            target = destination / relative
            target.parent.mkdir(parents=True, exist_ok=True)
            with atomic(target) as tmp:
                tmp.write_bytes(source.read_bytes())
            written.append(target)
    except OSError as exc:
        raise PinforceError(
            f"cannot write the examples into {destination}: {exc.strerror or exc}; give a writable folder"
        ) from None
    return written
