"""The one build step beyond pyproject.toml: robots/ and examples/ ship inside the package.

They are copied at build time into the wheel as ``pinforce/data/robots`` and
``pinforce/data/examples`` (read by :mod:`pinforce.shipped`), so that the repository's
folders stay the only copy. An editable install reads the checkout's folders instead.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
SHIPPED = ("robots", "examples")  # folders of the repository, kept at the same relative places
SUFFIXES = (".md", ".py", ".toml", ".urdf", ".xml")


def shipped_files(root: Path = ROOT) -> list[Path]:
    """The files that ship, relative to the repository (tests/test_shipped.py checks that
    pinforce.shipped finds the same)."""
    return [
        p.relative_to(root)
        for folder in SHIPPED
        for p in sorted((root / folder).rglob("*"))
        if p.is_file() and p.suffix in SUFFIXES and "__pycache__" not in p.parts
    ]


class BuildPyWithShipped(build_py):
    """build_py, then the shipped folders' files into ``<build_lib>/pinforce/data/``."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        data = Path(self.build_lib, "pinforce", "data")
        shutil.rmtree(data, ignore_errors=True)  # an in-tree build/ keeps files that are gone since
        for relative in shipped_files():
            target = data / relative
            self.mkpath(str(target.parent))
            self.copy_file(str(ROOT / relative), str(target))


if __name__ == "__main__":  # as setuptools' build backend runs it; a test imports shipped_files
    setup(cmdclass={"build_py": BuildPyWithShipped})
