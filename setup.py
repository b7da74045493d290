"""The one build step beyond pyproject.toml: robots/ and examples/ ship inside the package.

They are copied at build time into the wheel as ``pinforce/data/robots`` and
``pinforce/data/examples`` (read by :mod:`pinforce.shipped`), so that the repository's
folders stay the only copy. An editable install reads the checkout's folders instead.
"""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
SHIPPED = ("robots", "examples")  # folders of the repository, kept at the same relative places
SUFFIXES = (".md", ".py", ".toml", ".urdf")


class BuildPyWithShipped(build_py):
    """build_py, then the shipped folders' files into ``<build_lib>/pinforce/data/``."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        for folder in SHIPPED:
            for source in sorted((ROOT / folder).rglob("*")):
                if source.is_file() and source.suffix in SUFFIXES and "__pycache__" not in source.parts:
                    target = Path(self.build_lib, "pinforce", "data", source.relative_to(ROOT))
                    self.mkpath(str(target.parent))
                    self.copy_file(str(source), str(target))


setup(cmdclass={"build_py": BuildPyWithShipped})
