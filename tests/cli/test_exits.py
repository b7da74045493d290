"""Exit statuses and the guard: one line on stderr for an error, a warning, a diverged or interrupted run."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from helpers import PAPER, ROOT
from pinforce import signals
from pinforce.cli.exits import (
    EXIT_BAD_INPUT,
    EXIT_DIVERGED,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    Exit,
    exit_status,
    fail,
    guard,
)
from pinforce.errors import PinforceError, ScenarioError
from pinforce.files import UnwritableFolder, write_text
from pinforce.registry import PluginWarning
from pinforce.simulation.result import COMPLETED, DIVERGED, INTERRUPTED, Result


@pytest.fixture(autouse=True)
def fresh_signals() -> Iterator[None]:
    """Each test starts with no signal received and nothing written, and leaves the handlers as it found them
    (the guard installs pinforce's)."""
    previous = {s: signal.getsignal(s) for s in signals.SIGNALS}
    signals.install()
    yield
    signals.install()
    for s, handler in previous.items():
        signal.signal(s, handler)


def _stopped(body, capsys: pytest.CaptureFixture[str]) -> tuple[int, list[str]]:
    """Run ``body`` inside guard(): the exit status it ends with and the lines it printed on stderr."""
    with pytest.raises(Exit) as stop, guard():
        body()
    return stop.value.code, capsys.readouterr().err.splitlines()


def test_the_exit_statuses() -> None:
    assert (EXIT_OK, EXIT_DIVERGED, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED) == (0, 1, 2, 3, 130)
    assert issubclass(Exit, SystemExit)


def test_fail_prints_one_line_and_exits(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(Exit) as stop:
        fail("two\n   lines  of text", 7)
    assert stop.value.code == 7
    assert capsys.readouterr().err == "pinforce: two lines of text\n"


def test_a_pinforce_error_is_one_line_and_status_2(capsys: pytest.CaptureFixture[str]) -> None:
    def bad() -> None:
        raise ScenarioError("scenario x.toml: unknown key 'environment.stiffness';\nthe keys allowed are: Ke")

    status, lines = _stopped(bad, capsys)
    assert status == EXIT_BAD_INPUT
    assert lines == [
        "pinforce: error: scenario x.toml: unknown key 'environment.stiffness'; the keys allowed are: Ke"
    ]


def test_ctrl_c_is_status_130_and_says_truly_what_was_written(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    def interrupted() -> None:
        raise KeyboardInterrupt

    status, lines = _stopped(interrupted, capsys)
    assert status == EXIT_INTERRUPTED
    assert lines == ["pinforce: stopped before the simulation started (Ctrl-C); nothing was written"]

    def after_writing() -> None:
        write_text(tmp_path / "summary.json", "{}")
        raise KeyboardInterrupt

    status, lines = _stopped(after_writing, capsys)
    assert status == EXIT_INTERRUPTED
    assert lines == [f"pinforce: interrupted (Ctrl-C); results computed so far were written in {tmp_path}"]


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EDQUOT, errno.EROFS])
def test_a_full_disk_met_anywhere_is_status_2_naming_the_file(
    capsys: pytest.CaptureFixture[str], code: int
) -> None:
    def full() -> None:
        raise OSError(code, os.strerror(code), "runs/x/animation.html")

    status, lines = _stopped(full, capsys)
    assert status == EXIT_BAD_INPUT
    assert lines == [
        f"pinforce: error: runs/x/animation.html: {os.strerror(code)} "
        f"({'check its permissions' if code == errno.EROFS else 'free some space'}, or choose another folder)"
    ]


def test_an_os_error_that_is_not_the_disks_is_still_a_bug(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("PINFORCE_DEBUG", raising=False)

    def missing() -> None:
        raise FileNotFoundError(errno.ENOENT, "No such file or directory", "pinforce/data/x")

    status, lines = _stopped(missing, capsys)
    assert status == EXIT_INTERNAL and lines[0].startswith("pinforce: internal error: FileNotFoundError")


def test_an_unwritable_folder_after_a_divergence_is_status_1(capsys: pytest.CaptureFixture[str]) -> None:
    def full() -> None:
        raise UnwritableFolder("diverged at t = 0.1 s; but the run could not be written into out", 1)

    status, lines = _stopped(full, capsys)
    assert status == EXIT_DIVERGED and lines == [
        "pinforce: error: diverged at t = 0.1 s; but the run could not be written into out"
    ]


def test_an_internal_error_is_one_line_and_status_3(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("PINFORCE_DEBUG", raising=False)

    def broken() -> None:
        raise ValueError("a bug")

    status, lines = _stopped(broken, capsys)
    assert status == EXIT_INTERNAL
    assert (
        len(lines) == 1 and "internal error: ValueError: a bug" in lines[0] and "PINFORCE_DEBUG=1" in lines[0]
    )


def test_pinforce_debug_shows_the_internal_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PINFORCE_DEBUG", "1")
    with pytest.raises(ValueError, match="a bug"), guard():
        raise ValueError("a bug")


def test_nothing_wrong_passes_through(capsys: pytest.CaptureFixture[str]) -> None:
    with guard():
        value = 1 + 1
    assert value == 2 and capsys.readouterr().err == ""


def test_a_warning_inside_the_guard_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    previous = warnings.showwarning
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        with guard():
            warnings.warn(
                "pinforce: the controller plug-in 'x' cannot\n be loaded", PluginWarning, stacklevel=1
            )
            warnings.warn("a second one", UserWarning, stacklevel=1)
    assert capsys.readouterr().err.splitlines() == [
        "pinforce: warning: the controller plug-in 'x' cannot be loaded",
        "pinforce: warning: a second one",
    ]
    assert warnings.showwarning is previous  # the guard puts the usual printing back


def test_the_guard_puts_warnings_back_after_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    previous = warnings.showwarning

    def bad() -> None:
        raise PinforceError("no")

    assert _stopped(bad, capsys)[0] == EXIT_BAD_INPUT
    assert warnings.showwarning is previous


def _result(status: str, message: str = "") -> Result:
    t = np.array([0.0, 1e-3])
    two, three = np.zeros((2, 2)), np.zeros((2, 3))
    return Result(
        t, three, three, two, two, two, two, three, two, 1e-3, "rk4", status=status, message=message
    )


def test_exit_status_of_each_kind_of_run(capsys: pytest.CaptureFixture[str]) -> None:
    assert exit_status(_result(COMPLETED)) == EXIT_OK
    assert capsys.readouterr().err == ""
    assert exit_status(_result(DIVERGED, "simulation diverged at t = 0.5 s")) == EXIT_DIVERGED
    assert capsys.readouterr().err.splitlines() == [
        "pinforce: simulation diverged at t = 0.5 s; results up to then were written"
    ]
    assert exit_status(_result(INTERRUPTED, "interrupted at t = 0.2 s"), "runs/x") == EXIT_INTERRUPTED
    assert capsys.readouterr().err.splitlines() == [
        "pinforce: interrupted at t = 0.2 s (Ctrl-C); results up to then were written in runs/x"
    ]


def test_a_run_completed_then_stopped_in_the_viewer_earns_the_signals_status(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(signals.Interrupted):
        os.kill(os.getpid(), signal.SIGHUP)  # caught by the viewer's hold loop
    assert exit_status(_result(COMPLETED), "runs/x") == 129
    assert capsys.readouterr().err.splitlines() == [
        "pinforce: stopped (SIGHUP) after the run completed; its results are in runs/x"
    ]


def test_a_plugin_that_does_not_load_costs_one_warning_line(tmp_path: Path) -> None:
    """An installed package whose entry point does not import: `pinforce types` and a run that does not use it
    go on, with one warning line each, and no traceback."""
    site = tmp_path / "site"
    info = site / "broken_plugin-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[pinforce.controllers]\nbroken = no_such_module_xyz:Law\n")
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(site))
    env.pop("PINFORCE_DEBUG", None)

    def pinforce(*args: str | Path) -> subprocess.CompletedProcess[str]:
        command = [sys.executable, "-m", "pinforce", *map(str, args)]
        return subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env, timeout=120)

    def one_warning(proc: subprocess.CompletedProcess[str]) -> None:
        assert proc.returncode == 0, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
        assert lines[0].startswith("pinforce: warning: the controller plug-in 'broken'")
        assert "no_such_module_xyz:Law" in lines[0] and "ModuleNotFoundError" in lines[0]

    listing = pinforce("types", "controller")
    one_warning(listing)
    assert '"robust": law (8)' in listing.stdout and '"broken"' not in listing.stdout
    run = pinforce(
        "run", PAPER, "--no-viewer", "--set", "simulation.duration=0.05", "--out", tmp_path / "out"
    )
    one_warning(run)
    assert (tmp_path / "out" / "summary.json").is_file()


def test_a_ctrl_c_that_a_library_swallows_while_the_run_is_built_still_stops_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """trimesh catches BaseException while yourdfpy imports it: the signal is noted and acted on."""
    from pinforce.cli.main import main
    from pinforce.scenario import build as build_module

    load_robot = build_module.load_robot

    def swallowing(scenario):  # type: ignore[no-untyped-def]
        try:
            os.kill(os.getpid(), signal.SIGINT)
        except BaseException:
            pass
        return load_robot(scenario)

    monkeypatch.setattr(build_module, "load_robot", swallowing)
    out = tmp_path / "run"
    status = main(["run", str(PAPER), "--no-viewer", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 130
    assert err == ["pinforce: stopped before the simulation started (Ctrl-C); nothing was written"]
    assert not out.exists() and list(tmp_path.iterdir()) == []  # nothing was simulated, so nothing is written


def test_a_reader_that_leaves_early_costs_the_run_nothing(tmp_path: Path) -> None:
    """``pinforce run ... | head -1``: the pipe closes after the first line; the run still writes its
    folder and exits with its own status, without an internal error."""
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pinforce",
            "run",
            str(PAPER),
            "--no-viewer",
            "--out",
            str(tmp_path / "r"),
            "--set",
            "simulation.duration=0.1",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None and proc.stderr is not None
    assert proc.stdout.readline().startswith("condition (10) holds")
    proc.stdout.close()
    stderr = proc.stderr.read()
    assert proc.wait(timeout=60) == 0, stderr
    assert "internal error" not in stderr and (tmp_path / "r" / "summary.json").exists()


# A full disk while a run is written: simulated by the writers of the run's files raising ENOSPC after
# writing part of their temporary file, as a real one does.
SHORT = ["--no-viewer", "--set", "simulation.duration=0.05"]


def _full_disk(monkeypatch: pytest.MonkeyPatch, writer: str) -> None:
    from matplotlib.figure import Figure

    def full(target: object, *args: object, **kwargs: object) -> None:
        Path(str(target)).write_bytes(b"PK\x03\x04 half")  # what reached the disk before it filled
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    if writer == "arrays":
        monkeypatch.setattr(np, "savez_compressed", full)
    else:
        monkeypatch.setattr(Figure, "savefig", lambda self, target, *a, **k: full(target))


def _every_file(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("writer", ["arrays", "figure"])
def test_a_full_disk_while_the_run_is_written_is_status_2_and_keeps_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], writer: str
) -> None:
    """trajectory.npz (the first file) or a figure (after summary.json): no file of the run is kept, no
    temporary, no 0-byte file, no folder; one line naming the folder; never status 3."""
    from pinforce.cli.main import main

    _full_disk(monkeypatch, writer)
    out = tmp_path / "out"
    status = main(["run", str(PAPER), *SHORT, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == EXIT_BAD_INPUT, err
    assert err == [
        f"pinforce: error: the run could not be written into {out}: No space left on device; nothing of it "
        "was kept (free some space or choose another --out)"
    ]
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_over_a_previous_run_keeps_it_byte_for_byte(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pinforce.cli.main import main

    out = tmp_path / "ow"
    assert main(["run", str(PAPER), *SHORT, "--out", str(out)]) == EXIT_OK
    before = _every_file(out)
    _full_disk(monkeypatch, "figure")
    status = main(
        ["run", str(PAPER), *SHORT, "--out", str(out), "--overwrite", "--set", "controller.type=pd"]
    )
    err = [line for line in capsys.readouterr().err.strip().splitlines() if "warning:" not in line]
    assert status == EXIT_BAD_INPUT and len(err) == 1 and f"could not be written into {out}" in err[0]
    assert _every_file(out) == before and [p.name for p in tmp_path.iterdir()] == ["ow"]


def test_a_full_disk_after_a_divergence_is_status_1_naming_the_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pinforce.cli.main import main

    _full_disk(monkeypatch, "arrays")
    out = tmp_path / "out"
    argv = [
        "run",
        str(PAPER),
        "--no-viewer",
        "--set",
        "simulation.dt=4e-3",
        "--allow-unstable",
        "--out",
        str(out),
    ]
    status = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert status == EXIT_DIVERGED and len(err) == 1, err
    assert "diverged at t = " in err[0] and f"but the run could not be written into {out}" in err[0]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("encoding", ["ascii", "latin-1"])
def test_pinforce_types_prints_under_an_encoding_without_its_units(encoding: str) -> None:
    """N·m and Δ are escaped where stdout's encoding lacks them (it was a UnicodeEncodeError, status 3)."""
    env = {**os.environ, "PYTHONIOENCODING": encoding}
    proc = subprocess.run(
        [sys.executable, "-m", "pinforce", "types"], capture_output=True, env=env, timeout=120, check=False
    )
    assert proc.returncode == 0 and proc.stderr == b"", proc.stderr
    text = proc.stdout.decode(encoding)
    assert "Kv [N\\xb7s/m]" in text or "Kv [N·s/m]" in text
    assert '"robust"' in text and "Traceback" not in text
