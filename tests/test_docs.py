"""What the docs cite exists: every test file and test named, every source module and example."""

from __future__ import annotations

import re
from pathlib import Path

from helpers import ROOT

DOCS = [ROOT / "README.md", ROOT / "robots" / "planar3" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
CITED_FILE = re.compile(r"`((?:tests|src|examples|benchmarks)/[\w/.-]+\.(?:py|toml))(?:::(\w+))?")
CITED_TEST = re.compile(r"`(test_\w+\.py)::(\w+)")


def test_every_cited_file_and_test_exists() -> None:
    missing = []
    for doc in DOCS:
        text = doc.read_text()
        for path, test in CITED_FILE.findall(text):
            target = ROOT / path
            if not target.is_file():
                missing.append(f"{doc.name}: {path}")
            elif test and not re.search(rf"^(async )?def {test}\(", target.read_text(), re.M):
                missing.append(f"{doc.name}: {path}::{test}")
        for name, test in CITED_TEST.findall(text):  # a test cited by file name alone
            files = list((ROOT / "tests").rglob(name))
            if not any(re.search(rf"^def {test}\(", f.read_text(), re.M) for f in files):
                missing.append(f"{doc.name}: {name}::{test}")
    assert missing == []


EXTENDING = ROOT / "docs" / "extending.md"
FENCE = re.compile(r"^```(\w+)([^\n]*)\n(.*?)^```$", re.M | re.S)


def _blocks(doc: Path, language: str) -> list[tuple[int, str, str]]:
    """The fenced blocks of a language: (line, info after the language, code)."""
    text = doc.read_text()
    return [
        (text.count("\n", 0, m.start()) + 2, m.group(2).strip(), m.group(3))
        for m in FENCE.finditer(text)
        if m.group(1) == language
    ]


def test_extending_s_code_blocks_run(monkeypatch) -> None:
    """Every Python block of docs/extending.md that is not an excerpt runs, in order, in one
    namespace, from the repository's root (as the page's commands do)."""
    monkeypatch.chdir(ROOT)
    namespace: dict[str, object] = {"__name__": "extending_md"}
    ran = 0
    for line, info, code in _blocks(EXTENDING, "python"):
        if not info.startswith("file="):
            exec(compile(code, f"docs/extending.md:{line}", "exec"), namespace)
            ran += 1
    assert ran >= 2  # what a law reads, and press() for a curved surface


def test_extending_s_excerpts_are_in_their_files() -> None:
    """A block marked ``file=PATH`` is an excerpt: its lines appear in PATH in the same order
    (``...`` stands for lines left out), so the page cannot drift from the example."""
    excerpts = [
        (line, info, code) for lang in ("python", "toml") for line, info, code in _blocks(EXTENDING, lang)
    ]
    marked = [(line, info[len("file=") :], code) for line, info, code in excerpts if info.startswith("file=")]
    assert {path for _, path, _ in marked} >= {"examples/plugins/ball.py", "examples/plugins/joint_pd.py"}
    for line, path, code in marked:
        lines = iter((ROOT / path).read_text().splitlines())
        for wanted in code.splitlines():
            if wanted.strip() in ("", "..."):
                continue
            assert any(have == wanted for have in lines), f"extending.md:{line}: {wanted!r} not in {path}"


def test_extending_s_tables_name_every_field_a_law_reads() -> None:
    from dataclasses import fields

    import pinforce
    from pinforce.robot.model import Pose

    text = EXTENDING.read_text()
    named = [f"`state.{f}`" for f in pinforce.KinematicState._fields]
    named += [f"`state.pose.{f}`" for f in Pose._fields]
    named += [f"`ref.{f}`" for f in pinforce.Reference._fields]
    named += [f"`context.{f.name}`" for f in fields(pinforce.ControllerContext)]
    assert [n for n in named if n not in text] == []


def test_the_environment_keys_are_public() -> None:
    import pinforce
    from pinforce.world.environments import base

    assert (pinforce.KE, pinforce.DELTA_KE) == (base.KE, base.DELTA_KE)
    assert {"KE", "DELTA_KE"} <= set(pinforce.__all__)
    assert "pinforce.world.environments.base" not in (ROOT / "examples" / "plugins" / "ball.py").read_text()


def test_the_readme_layout_lists_every_subpackage_module_benchmark_and_doc() -> None:
    text = (ROOT / "README.md").read_text()
    layout = text[text.index("## Layout") :]
    layout = layout[: layout.index("```", layout.index("```") + 3)]
    src = ROOT / "src" / "pinforce"
    packages = sorted({p.parent.relative_to(src).as_posix() for p in src.rglob("*.py") if p.parent != src})
    modules = [p.name for p in sorted(src.glob("*.py")) if not p.stem.startswith("_")]
    benchmarks = [p.name for p in sorted((ROOT / "benchmarks").glob("*.py"))]
    missing = [f"src/pinforce/{p}/" for p in packages if f"{p}/" not in layout]
    missing += [f"src/pinforce/{name}" for name in modules if name not in layout]
    missing += [f"benchmarks/{name}" for name in benchmarks if name not in layout]
    docs = sorted((ROOT / "docs").glob("*.md"))
    missing += [f"docs/{p.name}" for p in docs if not re.search(rf"\b{p.stem}\b", layout)]
    assert missing == []
