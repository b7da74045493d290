"""SIGINT, SIGTERM and SIGHUP: raised as Interrupted, noted while deferred or held, exit statuses 130, 143
and 129, and a message that says what was written."""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator

import pytest

from pinforce import signals


@pytest.fixture(autouse=True)
def handlers() -> Iterator[None]:
    previous = {s: signal.getsignal(s) for s in signals.SIGNALS}
    signals.install()
    yield
    signals.install()  # no signal received, nothing written, for the tests that follow
    for s, handler in previous.items():
        signal.signal(s, handler)


def test_a_signal_raises_interrupted_with_its_number() -> None:
    with pytest.raises(signals.Interrupted) as info:
        os.kill(os.getpid(), signal.SIGTERM)
    assert info.value.signum == signal.SIGTERM and isinstance(info.value, KeyboardInterrupt)
    assert signals.exit_status() == 143 and signals.name() == "SIGTERM"


def test_sighup_is_handled_like_sigterm_and_exits_129() -> None:
    with pytest.raises(signals.Interrupted) as info:
        os.kill(os.getpid(), signal.SIGHUP)
    assert info.value.signum == signal.SIGHUP
    assert signals.exit_status() == 129 and signals.name() == "SIGHUP"


def test_ctrl_c_exits_130() -> None:
    with pytest.raises(signals.Interrupted):
        os.kill(os.getpid(), signal.SIGINT)
    assert signals.exit_status() == 130 and signals.name() == "Ctrl-C"


def test_deferred_lets_the_block_finish_then_raises() -> None:
    finished = False
    with pytest.raises(signals.Interrupted):
        with signals.deferred():
            os.kill(os.getpid(), signal.SIGTERM)
            finished = True
    assert finished


def test_deferred_does_not_raise_a_signal_that_came_before_it() -> None:
    with pytest.raises(signals.Interrupted):
        os.kill(os.getpid(), signal.SIGINT)
    with signals.deferred():
        pass  # the earlier signal was handled (the loop stopped): nothing to raise


def test_nested_deferred_blocks_raise_at_the_end_of_the_outermost() -> None:
    inner_done = False
    with pytest.raises(signals.Interrupted):
        with signals.deferred():
            with signals.deferred():
                os.kill(os.getpid(), signal.SIGHUP)
            inner_done = True
    assert inner_done


def test_a_signal_held_after_the_loop_is_raised_once_the_files_are_written() -> None:
    """held(): noted and left pending; the next deferred() block (the writing) raises it at its end."""
    with signals.held():
        os.kill(os.getpid(), signal.SIGTERM)
    written = False
    with pytest.raises(signals.Interrupted) as info:
        with signals.deferred():
            written = True
    assert written and info.value.signum == signal.SIGTERM
    with signals.deferred():
        pass  # raised once only


def test_raise_pending_acts_on_a_held_signal_before_other_work() -> None:
    with signals.held():
        os.kill(os.getpid(), signal.SIGINT)
    with pytest.raises(signals.Interrupted):
        signals.raise_pending()
    signals.raise_pending()  # once


def test_the_outcome_says_what_was_written(tmp_path) -> None:
    assert signals.outcome() == "stopped before the simulation started (Ctrl-C); nothing was written"
    signals.simulation_started()
    assert signals.outcome() == "interrupted (Ctrl-C) before the results were written; nothing was written"
    from pinforce.files import write_text

    write_text(tmp_path / "summary.json", "{}")
    assert signals.outcome() == f"interrupted (Ctrl-C); results computed so far were written in {tmp_path}"
    signals.forget_written()
    assert "nothing was written" in signals.outcome()
    signals.install()  # a new command: nothing started, nothing written
    assert signals.outcome().startswith("stopped before the simulation started")


def test_a_swallowed_signal_is_raised_at_the_next_checkpoint() -> None:
    try:
        os.kill(os.getpid(), signal.SIGINT)
    except BaseException:  # as trimesh does while yourdfpy imports it
        pass
    with pytest.raises(signals.Interrupted):
        signals.checkpoint()


def test_no_signal_no_checkpoint() -> None:
    signals.checkpoint()
    assert signals.received() is None and signals.exit_status() == 130


def test_a_second_signal_exits_at_once() -> None:
    import subprocess
    import sys

    code = (
        "import os, signal, time\n"
        "from pinforce import signals\n"
        "signals.install()\n"
        "try:\n"
        "    os.kill(os.getpid(), signal.SIGINT)\n"
        "except KeyboardInterrupt:\n"
        "    pass  # the first one stopped the work; the program goes on cleaning up\n"
        "os.kill(os.getpid(), signal.SIGTERM)\n"
        "time.sleep(30)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=20)
    assert proc.returncode == 143 and proc.stderr == ""
