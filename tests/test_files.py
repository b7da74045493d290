"""Atomic writes: the previous file or the new one, never a broken one."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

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
