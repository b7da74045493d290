"""The package's shape: no import circles, no side effect on import, no type dispatch outside the
registries, tests that mirror the modules."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

from helpers import ROOT

SRC = ROOT / "src" / "pinforce"


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in SRC.rglob("*.py")}


def _runtime_imports(path: Path) -> set[str]:
    """The pinforce modules a module imports when it runs (function-level imports included,
    ``if TYPE_CHECKING:`` blocks excluded)."""

    def walk(node: ast.AST):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and getattr(child.test, "id", "") == "TYPE_CHECKING":
                continue
            yield child
            yield from walk(child)

    found = set()
    for node in walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("pinforce"):
            for alias in node.names:
                full = f"{node.module}.{alias.name}"
                found.add(full if full in MODULES else node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("pinforce")}
    return {m for m in found if m in MODULES}


def test_no_module_imports_itself_through_others() -> None:
    graph = {name: _runtime_imports(path) - {name} for name, path in MODULES.items()}
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(name: str, path: list[str]) -> None:
        state[name] = 1
        for dep in sorted(graph[name]):
            assert state.get(dep) != 1, "import circle: " + " -> ".join([*path, dep])
            if dep not in state:
                visit(dep, [*path, dep])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])


def test_import_pinforce_has_no_side_effects() -> None:
    heavy = ("matplotlib", "meshcat", "scipy", "dask", "distributed")
    code = f"import sys, pinforce; print(sorted(m for m in {heavy!r} if m in sys.modules))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "[]"


def test_nothing_outside_a_type_tests_its_concrete_class() -> None:
    """Figures, scene, metrics, build and summary ask the objects; no isinstance on a shipped type."""
    import pinforce

    concrete = {
        cls.__name__
        for registry in (pinforce.CONTROLLERS, pinforce.ENVIRONMENTS, pinforce.TRAJECTORIES)
        for _, cls in registry
    } | {"Saturated", "Delayed", "NoisyMeasurement", "ModelGravity", "NullSpacePosture"}
    offenders = []
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") in ("isinstance", "issubclass"):
                names = {n.id for n in ast.walk(node.args[1]) if isinstance(n, ast.Name)}
                if names & concrete:
                    offenders.append(f"{name}:{node.lineno}")
    assert offenders == []


def test_no_module_is_far_past_300_lines() -> None:
    long = {name: n for name, p in MODULES.items() if (n := len(p.read_text().splitlines())) > 320}
    assert long == {}


# Modules of declarations only, with no behaviour of their own to test.
WITHOUT_BEHAVIOUR = {
    "context.py": "frozen dataclasses",
    "outcome.py": "a dataclass",
    "state.py": "named tuples",
}


def test_every_module_with_code_has_a_test_file_in_the_same_layout() -> None:
    missing = []
    for path in MODULES.values():
        if path.name in ("__init__.py", "__main__.py", *WITHOUT_BEHAVIOUR):
            continue
        test = ROOT / "tests" / path.parent.relative_to(SRC) / f"test_{path.stem}.py"
        if not test.is_file():
            missing.append(str(test.relative_to(ROOT)))
    assert missing == []
