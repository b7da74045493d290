"""The compile cache loads only what it built: the user's own folder and files, each library's hash
against the record written when it was built; anything else is rebuilt (a corrupt, replaced, planted
or foreign library, a refused folder), and what a killed compile left is removed at the next use."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from helpers import ROOT, ulps
from pinforce.compiled import cache, codegen

needs_cc = pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
as_root = pytest.mark.skipif(os.geteuid() != 0, reason="a file of another uid needs root to make")
OTHER_UID = 4242  # a uid no process of the tests runs as
X = np.array([0.3, -1.2])


def _function(scale: float) -> ca.Function:
    x = ca.SX.sym("x", 2)
    return ca.Function("poly", [x], [scale * ca.sin(x) * x[0] + x[1] ** 3])


def _assert_right(call: codegen.Call, scale: float = 2.5) -> None:
    expected = np.array(_function(scale)(X))
    np.testing.assert_allclose(call(X)[0], expected, rtol=0.0, atol=ulps(expected))


def _notices(err: str) -> list[str]:
    """pinforce's lines on stderr (a sweep's progress bar may precede one on its line)."""
    lines = err.replace("\r", "\n").splitlines()
    return [line[line.index("pinforce: ") :] for line in lines if "pinforce: " in line]


@pytest.fixture
def fresh(monkeypatch, tmp_path: Path) -> Path:
    """A cache folder not made yet, no notice said yet, private folders made in the test's folder."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("PINFORCE_CACHE_DIR", str(folder))
    (tmp_path / "tmp").mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    monkeypatch.setattr(cache, "_notified", set())
    monkeypatch.setattr(cache, "_private", {})
    return folder


def _library(folder: Path) -> Path:
    """The library of ``_function(2.5)``, built into the empty cache ``folder``."""
    codegen.compiled(_function(2.5))
    (library,) = folder.glob("poly-*.so")
    return library


def _replace(library: Path, source: Path) -> None:
    """``library`` replaced by a copy of ``source``, by a rename: this process may have the old one loaded."""
    shutil.copyfile(source, library.with_name("new.bin"))
    os.replace(library.with_name("new.bin"), library)


def _planted(where: Path, marker: Path) -> Path:
    """A library whose constructor, run when it is loaded, creates ``marker``."""
    c_file = where / "planted.c"
    c_file.write_text(
        "#include <stdio.h>\n"
        "__attribute__((constructor)) static void planted(void) {\n"
        f'  FILE *f = fopen("{marker}", "w");\n  if (f) fclose(f);\n}}\n'
    )
    library = where / "planted.so"
    subprocess.run([codegen.compiler(), "-shared", "-fPIC", str(c_file), "-o", str(library)], check=True)
    return library


def test_the_cache_folder_is_the_users_and_made_0700(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.delenv("PINFORCE_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_dir() == tmp_path / "xdg" / "pinforce"
    monkeypatch.setenv("PINFORCE_CACHE_DIR", str(tmp_path / "mine"))
    assert cache.cache_dir() == tmp_path / "mine"
    old = os.umask(0)  # the mode is the folder's own, not the umask's
    try:
        assert cache.folder() == tmp_path / "mine"
    finally:
        os.umask(old)
    assert (tmp_path / "mine").stat().st_mode & 0o777 == 0o700


@needs_cc
def test_a_replaced_library_is_rebuilt_not_loaded(fresh: Path, capsys) -> None:
    library = _library(fresh)
    codegen.compiled(_function(3.0))  # the same symbols, other numbers
    (impostor,) = set(fresh.glob("poly-*.so")) - {library}
    _replace(library, impostor)
    capsys.readouterr()
    _assert_right(codegen.compiled(_function(2.5)))
    (line,) = _notices(capsys.readouterr().err)
    assert str(library) in line and "does not match the SHA-256 recorded" in line and "rebuilding" in line
    assert cache.check(library) == ""  # rebuilt, its record written again
    _assert_right(codegen.compiled(_function(2.5)))
    assert not _notices(capsys.readouterr().err)


def _chown(path: Path) -> None:
    os.chown(path, OTHER_UID, OTHER_UID, follow_symlinks=False)


def _symlink(path: Path) -> None:
    copy = path.with_name("elsewhere.bin")
    shutil.copyfile(path, copy)
    path.unlink()
    path.symlink_to(copy)


FOREIGN: dict[str, tuple[Callable[[Path], None], bool, str]] = {  # damage, on the record?, the notice
    "library of another uid": (_chown, False, f"is owned by uid {OTHER_UID}, not by you"),
    "record of another uid": (_chown, True, "has a record poly-"),
    "library writable by group": (
        lambda p: p.chmod(0o775),
        False,
        "is writable by group or others (mode 775)",
    ),
    "record writable by others": (lambda p: p.chmod(0o646), True, "writable by group or others (mode 646)"),
    "library as a symbolic link": (_symlink, False, "is a symbolic link"),
    "record as a FIFO": (lambda p: (p.unlink(), os.mkfifo(p)), True, "that is not a regular file"),
}


@needs_cc
@pytest.mark.parametrize("case", FOREIGN)
def test_a_file_not_the_users_alone_is_rebuilt_though_its_hash_matches(fresh: Path, capsys, case) -> None:
    damage, on_record, fragment = FOREIGN[case]
    if damage is _chown and os.geteuid() != 0:
        pytest.skip("a file of another uid needs root to make")
    library = _library(fresh)
    damage(cache.record_of(library) if on_record else library)
    capsys.readouterr()
    _assert_right(codegen.compiled(_function(2.5)))
    (line,) = _notices(capsys.readouterr().err)
    assert str(library) in line and fragment in line and "rebuilding it, not loading it" in line
    assert cache.check(library) == ""
    for path in (library, cache.record_of(library)):
        info = path.lstat()
        assert info.st_uid == os.geteuid() and not info.st_mode & 0o022 and not path.is_symlink()


FOLDERS: dict[str, Callable[[Path], None]] = {
    "writable by others": lambda p: p.chmod(0o777),
    "owned by another uid": _chown,
}


@needs_cc
@pytest.mark.parametrize("case", FOLDERS)
def test_a_cache_folder_not_the_users_alone_is_not_used(fresh: Path, tmp_path: Path, capsys, case) -> None:
    """A library with a constructor and a record that matches it, in a folder others could write:
    never loaded, nothing written there; the process compiles into a private folder."""
    if case == "owned by another uid" and os.geteuid() != 0:
        pytest.skip("a folder of another uid needs root to make")
    library = _library(fresh)
    marker = tmp_path / "planted-ran"
    _replace(library, _planted(tmp_path, marker))
    cache.write_record(library)
    FOLDERS[case](fresh)
    before = {p.name: p.stat().st_mtime_ns for p in fresh.iterdir()}
    capsys.readouterr()
    _assert_right(codegen.compiled(_function(2.5)))
    assert not marker.exists()
    (line,) = _notices(capsys.readouterr().err)
    assert f"the compile cache {fresh} " in line and "nothing in it is loaded" in line
    assert ("chmod 700 it" in line) == (case == "writable by others")
    assert {p.name: p.stat().st_mtime_ns for p in fresh.iterdir()} == before
    private = cache._private[str(fresh)]
    assert private.stat().st_mode & 0o777 == 0o700 and cache.check(private / library.name) == ""


@needs_cc
@pytest.mark.parametrize("case", ["a file", "under a file"])
def test_a_cache_folder_that_cannot_be_made_is_replaced_by_a_private_one(
    monkeypatch, fresh: Path, capsys, case: str
) -> None:
    fresh.write_text("not a folder")
    where = fresh if case == "a file" else fresh / "cache"
    monkeypatch.setenv("PINFORCE_CACHE_DIR", str(where))
    _assert_right(codegen.compiled(_function(2.5)))
    (line,) = _notices(capsys.readouterr().err)
    reason = "is not a folder" if case == "a file" else "cannot be made"
    assert f"the compile cache {where} {reason}" in line and "set PINFORCE_CACHE_DIR" in line
    assert fresh.read_text() == "not a folder"
    assert list(cache._private[str(where)].glob("poly-*.so"))


@needs_cc
def test_a_corrupt_or_planted_library_neither_crashes_nor_runs_in_a_sweep(tmp_path: Path) -> None:
    """Through the command line: one cached library truncated to 1000 bytes (was: SIGBUS, exit 135),
    the other replaced by one with a constructor (was: it ran). The sweep rebuilds both, exits 0 and
    writes the same table."""
    env = dict(os.environ, PINFORCE_CACHE_DIR=str(tmp_path / "cache"), MPLBACKEND="Agg")

    def sweep(out: str) -> subprocess.CompletedProcess[str]:
        command = [sys.executable, "-m", "pinforce", "sweep", "examples/sweeps/tiny.toml", "--serial"]
        return subprocess.run(
            [*command, "--out", str(tmp_path / out)],
            cwd=ROOT,
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )

    first = sweep("first")
    assert first.returncode == 0, first.stderr
    truncated, replaced = sorted((tmp_path / "cache").glob("run-*.so"))
    with truncated.open("r+b") as file:
        file.truncate(1000)
    marker = tmp_path / "planted-ran"
    shutil.copyfile(_planted(tmp_path, marker), replaced)
    again = sweep("again")
    assert again.returncode == 0 and "Traceback" not in again.stderr, again.stderr
    assert not marker.exists()
    lines = _notices(again.stderr)
    assert len(lines) == 2 and all("does not match the SHA-256 recorded" in line for line in lines)
    assert {truncated.name, replaced.name} == {Path(line.split()[4]).name for line in lines}
    assert (tmp_path / "again" / "runs.csv").read_bytes() == (tmp_path / "first" / "runs.csv").read_bytes()
    assert cache.check(truncated) == "" and cache.check(replaced) == ""


@needs_cc
def test_a_killed_compile_leaves_nothing_after_the_next_use(fresh: Path, tmp_path: Path) -> None:
    started, cc = tmp_path / "started", tmp_path / "slow-cc"
    cc.write_text(f'#!/bin/sh\n: > "{started}"\nexec sleep 600\n')
    cc.chmod(0o755)
    code = "import casadi as ca; from pinforce.compiled import codegen; x = ca.SX.sym('x'); "
    code += "codegen.compiled(ca.Function('square', [x], [x * x]))"
    proc = subprocess.Popen(
        [sys.executable, "-c", code], env=dict(os.environ, CC=str(cc)), start_new_session=True, cwd=ROOT
    )
    try:
        deadline = time.monotonic() + 120.0
        while not started.exists():
            assert proc.poll() is None and time.monotonic() < deadline, "the compile never started"
            time.sleep(0.05)
        (left,) = (p for p in fresh.iterdir() if p.name.startswith("tmp"))
        assert (left / "loop.c").exists()
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert left.exists()  # what the killed compile left
    _assert_right(codegen.compiled(_function(2.5)))  # the next use
    assert not left.exists() and not [p for p in fresh.iterdir() if p.name.startswith("tmp")]


@needs_cc
def test_two_processes_building_the_same_code_at_once_leave_a_sound_cache(fresh: Path) -> None:
    code = "import numpy as np, casadi as ca; from pinforce.compiled import codegen; x = ca.SX.sym('x', 2); "
    code += "f = ca.Function('poly', [x], [2.5 * ca.sin(x) * x[0] + x[1] ** 3]); X = np.array([0.3, -1.2]); "
    code += "print(*codegen.compiled(f)(X)[0].ravel())"
    command = [sys.executable, "-c", code]
    procs = [
        subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True),
        subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True),
    ]  # at once
    expected = np.array(_function(2.5)(X)).ravel()
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0 and not err, err
        got = np.array(out.split(), dtype=float)
        np.testing.assert_allclose(got, expected, rtol=0.0, atol=ulps(expected))
    (library,) = fresh.glob("poly-*.so")
    assert cache.check(library) == "" and sorted(p.name for p in fresh.iterdir()) == sorted(
        [library.name, cache.record_of(library).name]
    )


def test_stale_temporary_folders_are_those_of_dead_processes_or_old(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    dead, host = int(done.stdout), socket.gethostname()
    names = {
        f"tmp-{dead}@{host}-a": True,  # its process is dead
        f"tmp-{os.getpid()}@{host}-b": False,  # this process's
        f"tmp-{os.getppid()}@{host}-c": False,  # a live process's
        f"tmp-{dead}@another-host-d": False,  # another machine's (a shared home): by age only
        "tmpold12": True,  # older than STALE_AFTER
        "tmpnew34": False,
    }
    for name in names:
        (tmp_path / name).mkdir()
    (tmp_path / "tmpfile").write_text("")  # not a folder: kept
    old = time.time() - cache.STALE_AFTER - 60.0
    os.utime(tmp_path / "tmpold12", (old, old))
    removed = cache.clean_stale(tmp_path)
    assert {p.name for p in removed} == {name for name, stale in names.items() if stale}
    assert {p.name for p in tmp_path.iterdir()} == {name for name, stale in names.items() if not stale} | {
        "tmpfile"
    }
    os.utime(tmp_path / "tmpnew34", (old, old))
    assert cache.clean_stale(tmp_path, max_age=None) == []  # a private folder is removed only when dead
