"""Atomic writes: the previous file or the new one, never a broken one."""

from __future__ import annotations

import ast
import os
import stat
from pathlib import Path

import pytest

from helpers import ROOT
from pinforce.files import atomic, write_text


def test_a_write_replaces_the_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "summary.json"
    target.write_text("old")
    write_text(target, "new")
    assert target.read_text() == "new" and sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]


def test_an_interrupted_write_keeps_the_previous_file(tmp_path: Path) -> None:
    target = tmp_path / "trajectory.npz"
    target.write_text("previous run")
    with pytest.raises(KeyboardInterrupt):
        with atomic(target) as tmp:
            tmp.write_text("half a")
            raise KeyboardInterrupt
    assert target.read_text() == "previous run" and list(tmp_path.iterdir()) == [target]


def test_the_temporary_keeps_the_suffix_and_the_result_is_readable_like_any_file(tmp_path: Path) -> None:
    with atomic(tmp_path / "fig1_path.png") as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path
        tmp.write_bytes(b"png")
    mask = os.umask(0)
    os.umask(mask)
    mode = stat.S_IMODE((tmp_path / "fig1_path.png").stat().st_mode)
    assert mode == 0o666 & ~mask


def test_a_full_disk_keeps_the_previous_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    import errno

    target = tmp_path / "runs.csv"
    target.write_text("previous table")
    with pytest.raises(OSError, match="No space left"):
        with atomic(target) as tmp:
            tmp.write_bytes(b"half a ro")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    assert list(tmp_path.iterdir()) == [target] and target.read_text() == "previous table"


def test_text_is_written_as_utf8_whatever_the_locale(tmp_path: Path) -> None:
    """Under the C locale, without Python's coercion to UTF-8, a summary's "N·m" is still written."""
    import subprocess
    import sys

    code = "import sys; from pinforce.files import write_text; write_text(sys.argv[1], 'N\\u00b7m')"
    env = dict(os.environ, LC_ALL="C", PYTHONCOERCECLOCALE="0", PYTHONUTF8="0")
    target = tmp_path / "summary.json"
    proc = subprocess.run([sys.executable, "-c", code, str(target)], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    assert target.read_bytes() == "N·m".encode()


def test_a_write_is_noted_for_the_message_of_a_signal(tmp_path: Path) -> None:
    from pinforce import signals

    signals.forget_written()
    write_text(tmp_path / "sweep.json", "{}")
    assert "results computed so far were written in " + str(tmp_path) in signals.outcome()
    signals.forget_written()


def _mode_index(func: ast.expr) -> int | None:
    """Where a call's mode argument is: open(path, mode), os.fdopen(fd, mode), path.open(mode); None
    for read_text and write_text (text always), -1 for what is not a file's text (os.open, ...)."""
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
    owner = getattr(func.value, "id", "") if isinstance(func, ast.Attribute) else ""
    if name in ("read_text", "write_text"):
        return None if isinstance(func, ast.Attribute) else -1  # pinforce.files.write_text is UTF-8
    if name == "open" and owner in ("os", "self"):
        return -1  # a file descriptor, or a method of one of ours
    if name == "open":
        return 0 if isinstance(func, ast.Attribute) else 1
    return 1 if name == "fdopen" else -1


def _text_file_calls_without_encoding(source: str) -> list[int]:
    """The lines of ``source`` that open, read or write a text file without ``encoding=``: read_text(),
    write_text(s), open(p), Path.open(), os.fdopen(fd, "w"); binary modes ("rb", "wb") are not text."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call) or any(k.arg == "encoding" for k in node.keywords):
            continue
        at = _mode_index(node.func)
        if at == -1:
            continue
        modes = [k.value for k in node.keywords if k.arg == "mode"]
        mode = modes[0] if modes else node.args[at] if at is not None and len(node.args) > at else None
        if mode is not None and not (isinstance(mode, ast.Constant) and isinstance(mode.value, str)):
            continue  # not a mode we can read: zipfile's archive.open(info), which is binary, say
        if isinstance(mode, ast.Constant) and "b" in mode.value:
            continue
        found.append(node.lineno)
    return found


def test_every_text_file_pinforce_reads_or_writes_is_utf8() -> None:
    """TOML, URDF, JSON, CSV and HTML are UTF-8, whatever the locale (LC_ALL=C once refused paper.toml)."""
    src = ROOT / "src" / "pinforce"
    offenders = [
        f"{path.relative_to(src)}:{line}"
        for path in sorted(src.rglob("*.py"))
        for line in _text_file_calls_without_encoding(path.read_text(encoding="utf-8"))
    ]
    assert offenders == []
    assert _text_file_calls_without_encoding("p.read_text()\nopen(p)\np.open('w')\nos.fdopen(fd, 'w')\n") == [
        1,
        2,
        3,
        4,
    ]
    fine = "p.read_text(encoding='utf-8')\nopen(p, 'rb')\np.open('wb')\nos.open(p, 0)\np.read_bytes()\n"
    assert _text_file_calls_without_encoding(fine) == []
