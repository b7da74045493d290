"""Registries of types by name: controllers, environments, trajectories.

A scenario names a type by its registered name (``type = "robust"``) or as
``"module:Class"`` (gymnasium's entry-point form), importable from the scenario
file's folder or ``sys.path``. An installed package announces its types under
the entry-point groups ``pinforce.controllers``, ``pinforce.environments`` and
``pinforce.trajectories`` of its ``pyproject.toml``::

    [project.entry-points."pinforce.controllers"]
    my-law = "my_package.my_law:MyLaw"

Entry points are loaded on the first lookup; one that fails to import costs a
:class:`PluginWarning` naming it, never a run that does not use it.

A type is a class that derives from the kind's base class and defines ``title``
(a label for figures and summaries) and a ``from_params`` class method that builds
it, and usually ``KEYS`` (its table's :class:`~pinforce.schema.Key` s).

The registries remember the source file of every type from outside pinforce, so that
an error raised in a plug-in's code (its constructor, its ``compute``, even a
``SystemExit``) is told apart from a bug of pinforce's: :func:`plugin_failure` names it.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import os
import pkgutil
import sys
import types
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Generic, TypeVar

from pinforce.errors import PinforceError, ScenarioError

T = TypeVar("T")
REQUIRED_ATTRIBUTES = ("title", "from_params")  # defined by the type itself, not inherited from the base
_PINFORCE = os.path.dirname(os.path.realpath(__file__))
_PLUGIN_FILES: dict[str, str] = {}  # the real path of a plug-in type's source file -> "module:Class"


def _remember(cls: type) -> None:
    """Note the source file of ``cls`` if it is not one of pinforce's own."""
    file = getattr(sys.modules.get(cls.__module__), "__file__", None)
    if file:
        real = os.path.realpath(file)
        if not real.startswith(_PINFORCE + os.sep):
            _PLUGIN_FILES.setdefault(real, f"{cls.__module__}:{cls.__qualname__}")


def plugin_failure(exc: BaseException) -> str | None:
    """If ``exc`` was raised in the code of a plug-in type (or of what it called), one line naming
    the plug-in as ``module:Class``, the method and the error; None if no plug-in's code is in
    its traceback. The outermost plug-in frame names it: where pinforce called the plug-in."""
    tb: types.TracebackType | None = exc.__traceback__
    while tb is not None:
        code = tb.tb_frame.f_code
        spec = _PLUGIN_FILES.get(os.path.realpath(code.co_filename))
        if spec is not None:
            qualname = getattr(code, "co_qualname", code.co_name)  # Python 3.11+
            module = tb.tb_frame.f_globals.get("__name__", spec.partition(":")[0])
            head, _, method = qualname.rpartition(".")
            owner = f"{module}:{head.split('.')[0]}" if head else spec
            error = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
            return f"the plug-in {owner} failed in {method or qualname}: {error}"
        tb = tb.tb_next
    return None


class PluginWarning(UserWarning):
    """An installed plug-in could not be loaded; runs that do not use it are unaffected."""


class Registry(Generic[T]):
    """Types of one kind by name.

    Args:
        kind: what the types are, for messages (``"controller"``).
        base: the class every type derives from.
        group: the entry-point group that installed packages register under.
        package: the package whose every module is imported before the first lookup, so
            that a shipped type is one new module there and registers itself.
    """

    def __init__(self, kind: str, base: type, group: str, package: str = "") -> None:
        self.kind = kind
        self.base = base
        self.group = group
        self.package = package
        self._types: dict[str, type[T]] = {}
        self._entry_points_loaded = False

    def register(self, name: str) -> Callable[[type[T]], type[T]]:
        """A class decorator that registers the class under ``name``; the class is checked first."""

        def add(cls: type[T]) -> type[T]:
            self.add(name, cls)
            return cls

        return add

    def add(self, name: str, cls: type[T]) -> None:
        """Register ``cls`` under ``name`` (refused if the name is taken by another class)."""
        self.check(cls, name)
        if self._types.get(name, cls) is not cls:
            raise PinforceError(f"{self.kind} type '{name}' is already registered by {self._types[name]!r}")
        self._types[name] = cls
        cls.type_name = name  # type: ignore[attr-defined]
        _remember(cls)

    def check(self, cls: object, name: str) -> None:
        """Raise :class:`ScenarioError` naming what ``cls`` lacks to be a type of this kind."""
        if not isinstance(cls, type) or not issubclass(cls, self.base):
            raise ScenarioError(
                f"{self.kind} type '{name}' is {cls!r}, not a subclass of pinforce's {self.base.__name__}"
            )
        own = cls.__mro__[: cls.__mro__.index(self.base)]
        missing = [a for a in REQUIRED_ATTRIBUTES if not any(a in vars(c) for c in own)]
        abstract = sorted(getattr(cls, "__abstractmethods__", ()))
        if missing or abstract:
            lacks = [*missing, *abstract]
            raise ScenarioError(
                f"{self.kind} type '{name}' ({cls.__name__}) does not define {', '.join(lacks)}"
            )

    def names(self) -> list[str]:
        """The registered names, installed plug-ins included, sorted."""
        self._load_entry_points()
        return sorted(self._types)

    def __iter__(self) -> Iterator[tuple[str, type[T]]]:
        return iter([(name, self._types[name]) for name in self.names()])

    def get(self, name: str, search: Sequence[Path] = ()) -> type[T]:
        """The type registered as ``name``, or the class ``"module:Class"`` names.

        ``search``: folders to import ``module`` from before ``sys.path`` (the scenario's folder).
        Raises :class:`ScenarioError`: an unknown name (listing the registered ones), a module
        that does not import, or a class that is not a type of this kind (naming what it lacks).
        """
        if ":" in name:
            return self._import(name, search)
        self._load_entry_points()
        if name not in self._types:
            known = ", ".join(sorted(self._types))
            raise ScenarioError(
                f"unknown {self.kind} type '{name}'; the registered ones are: {known} "
                "(or give 'module:Class' for a class of your own)"
            )
        return self._types[name]

    def _import(self, spec: str, search: Sequence[Path]) -> type[T]:
        module_name, _, class_name = spec.partition(":")
        if not module_name or not class_name:
            raise ScenarioError(f"{self.kind} type '{spec}' is not of the form 'module:Class'")
        try:
            with _search_path(search):
                module = importlib.import_module(module_name)
        except (Exception, SystemExit) as exc:  # a module that calls sys.exit() on import does not import
            where = ", ".join([*map(str, search), "sys.path"])
            raise ScenarioError(
                f"{self.kind} type '{spec}': module '{module_name}' does not import "
                f"({type(exc).__name__}: {exc}); it is looked for in {where}"
            ) from None
        cls = getattr(module, class_name, None)
        if cls is None:
            raise ScenarioError(f"{self.kind} type '{spec}': module '{module_name}' has no '{class_name}'")
        self.check(cls, spec)
        _remember(cls)
        return cls

    def _load_entry_points(self) -> None:
        if self._entry_points_loaded:
            return
        self._entry_points_loaded = True
        if self.package:
            for module in pkgutil.iter_modules(importlib.import_module(self.package).__path__):
                importlib.import_module(f"{self.package}.{module.name}")
        for entry in importlib.metadata.entry_points(group=self.group):
            if entry.name in self._types:
                continue
            try:
                cls = entry.load()
                self.add(entry.name, cls)
            except (Exception, SystemExit) as exc:
                warnings.warn(
                    f"pinforce: the {self.kind} plug-in '{entry.name}' ({entry.value}, entry point group "
                    f"{self.group}) cannot be loaded and is skipped: {type(exc).__name__}: {exc}",
                    PluginWarning,
                    stacklevel=2,
                )


@contextmanager
def _search_path(folders: Sequence[Path]) -> Iterator[None]:
    """Put ``folders`` first on sys.path meanwhile."""
    added = [str(Path(f).resolve()) for f in folders]
    sys.path[:0] = added
    try:
        yield
    finally:
        for folder in added:
            if folder in sys.path:
                sys.path.remove(folder)
