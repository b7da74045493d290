"""Compiled once, cached by the code's hash, loaded the second time; no compiler: the interpreter."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import pinforce
from helpers import PAPER, ulps
from pinforce.compiled import cache, codegen
from pinforce.compiled.run import CompiledRun


def _function(scale: float) -> ca.Function:
    x = ca.SX.sym("x", 2)
    return ca.Function("poly", [x], [scale * ca.sin(x) * x[0] + x[1] ** 3])


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
def test_a_function_compiles_once_and_gives_the_same_values(compile_cache: Path) -> None:
    f = _function(2.5)
    native = codegen.compiled(f)
    libraries = sorted(compile_cache.glob("poly-*.so"))
    assert len(libraries) == 1
    stamp = libraries[0].stat().st_mtime_ns
    again = codegen.compiled(_function(2.5))  # the same code: loaded, not compiled
    assert sorted(compile_cache.glob("poly-*.so")) == libraries and libraries[0].stat().st_mtime_ns == stamp
    codegen.compiled(_function(3.0))  # other code, another library
    assert len(list(compile_cache.glob("poly-*.so"))) == 2
    x = np.array([0.3, -1.2])
    for call in (native, again):
        (out,) = call(x)
        assert isinstance(out, np.ndarray) and out.shape == (2, 1)
        np.testing.assert_allclose(out, np.array(f(x)), rtol=1e-15)


def test_without_a_compiler_the_interpreter_runs_it_with_a_notice(
    monkeypatch, capsys, tmp_path: Path
) -> None:
    monkeypatch.setenv("PINFORCE_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(codegen, "compiler", lambda: None)
    monkeypatch.setattr(cache, "_notified", set())
    f = _function(1.5)
    x = np.array([0.3, -1.2])
    for _ in range(2):
        np.testing.assert_array_equal(codegen.compiled(f)(x)[0], np.array(f(x)))
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no C compiler" in err  # one line, once
    assert not list(tmp_path.iterdir())


def test_a_failed_compilation_falls_back_with_its_reason(monkeypatch, capsys, tmp_path: Path) -> None:
    monkeypatch.setenv("PINFORCE_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(codegen, "compiler", lambda: "false")  # a 'compiler' that always fails
    monkeypatch.setattr(cache, "_notified", set())
    f = _function(0.5)
    np.testing.assert_array_equal(codegen.compiled(f)(np.ones(2))[0], np.array(f(np.ones(2))))
    assert "compiling the closed loop failed" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.so"))


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
def test_the_library_keys_on_the_flags_so_a_changed_flag_rebuilds(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setenv("PINFORCE_CACHE_DIR", str(tmp_path))
    compile_cache = tmp_path
    f = _function(4.25)
    codegen.compiled(f)
    (first,) = compile_cache.glob("poly-*.so")
    calls: list[list[str]] = []
    run = codegen.subprocess.run

    def spy(command: list[str], **kwargs):  # the compiler's command line, then the real call
        calls.append(list(command))
        return run(command, **kwargs)

    monkeypatch.setattr(codegen.subprocess, "run", spy)
    codegen.compiled(_function(4.25))  # the same code and flags: loaded, no compiler
    assert calls == []
    other = ("-O2", "-fPIC", "-shared")
    assert other != codegen.flags_for(codegen.source(f, tmp_path))
    monkeypatch.setattr(codegen, "flags_for", lambda code: other)
    (out,) = codegen.compiled(_function(4.25))(np.array([0.3, -1.2]))
    assert len(calls) == 1 and calls[0][1:4] == list(other)  # rebuilt, with the new flags
    assert {p.name for p in compile_cache.glob("poly-*.so")} - {first.name}  # another library beside
    np.testing.assert_allclose(out, np.array(f(np.array([0.3, -1.2]))), rtol=1e-15)


def test_long_code_is_compiled_at_Os_short_code_at_O3() -> None:
    """The level chosen per size (docs/performance.md): a 24-joint loop's C is about 243 000
    characters, a 3-joint one's 57 000."""
    assert codegen.flags_for("x" * 57_000) == ("-O3", *codegen.FLAGS)
    assert codegen.flags_for("x" * 243_000) == ("-Os", *codegen.FLAGS)
    assert codegen.flags_for("x" * codegen.LARGE)[0] == "-Os"


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
def test_Os_gives_the_results_of_O3_on_the_paper_loop(monkeypatch) -> None:
    """The level taken for long code keeps the results of -O3 to a few ulps, on the whole paper run
    (the same code, compiled at each level)."""
    setup = pinforce.build(pinforce.load_scenario(PAPER))
    results = []
    for level in ("-O3", "-Os"):
        monkeypatch.setattr(codegen, "flags_for", lambda code, level=level: (level, *codegen.FLAGS))
        results.append(CompiledRun.from_setup(setup).run(setup.controller, setup.environment, setup.q0))
    before, chosen = results
    assert chosen.status == before.status == "completed"
    for name, array in before.arrays().items():
        got = chosen.arrays()[name]
        assert got.shape == array.shape, name
        np.testing.assert_allclose(got, array, rtol=0.0, atol=ulps(array), err_msg=name)
