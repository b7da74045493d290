"""C code of a CasADi function, compiled once and cached by a hash of the code.

The function's C source (CasADi's code generator) is compiled with the C compiler
(``$CC``, else ``cc`` or ``gcc``) at ``-O3``, or ``-Os`` if it is long (:func:`flags_for`),
never ``-march=native`` nor ``-ffast-math``, into a shared library named by the
SHA-256 of the source, the flags and CasADi's version, in the cache folder of
:mod:`pinforce.compiled.cache` (``$PINFORCE_CACHE_DIR``, else
``$XDG_CACHE_HOME/pinforce``, else ``~/.cache/pinforce``), beside a record of the
library's own SHA-256. A second use of the same code loads the library, once the
cache has checked it (:func:`pinforce.compiled.cache.check`: the user's own files,
the hash of the record); anything else is rebuilt, never loaded. Without a compiler
(or if compiling fails) the function runs in CasADi's interpreter, with a one-line
notice.

The library is called through ``ctypes`` with numpy arrays as the function's own
memory (:class:`Native`): no conversion of the inputs or the outputs.
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib.metadata
import os
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

from pinforce.compiled import cache
from pinforce.compiled.cache import cache_dir, notice

__all__ = [
    "FLAGS",
    "LARGE",
    "Native",
    "cache_dir",
    "compiled",
    "compiler",
    "flags_for",
    "interpreted",
    "notice",
    "source",
]

FLAGS = ("-fPIC", "-shared")  # beside the optimisation level of flags_for
LARGE = 200_000  # [characters of C] from this size on, the code is compiled at -Os, not -O3


def flags_for(code: str) -> tuple[str, ...]:
    """The compiler's flags for ``code``: ``-O3`` below :data:`LARGE` characters, ``-Os`` from it on.

    The closed loop's C is RK4's four evaluations inlined below 6 joints (57 000 characters at 3),
    one called evaluation (:meth:`pinforce.compiled.loop.SymbolicLoop.stage`) and the step around it
    from 6 on (243 000 at 24). GCC's -O3 costs time more than
    linear in a function's length; on long code -Os compiles it in half the time or less and runs it
    as fast, while on short code -O3 runs 5-15 % faster for under a second of compiling
    (docs/performance.md, issue 22, point 6). No level changes the results: no -ffast-math, and no
    FMA contraction without -march."""
    return ("-O3" if len(code) < LARGE else "-Os", *FLAGS)


def compiler() -> str | None:
    """The C compiler to use, or None if there is none."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return name
    return None


def source(function: ca.Function, where: Path) -> str:
    """The C source of ``function`` and what it calls (generated in a temporary folder in ``where``)."""
    with cache.scratch(where) as tmp:
        gen = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
        gen.add(function)
        gen.generate(str(tmp) + os.sep)
        return (tmp / f"{function.name()}.c").read_text(encoding="utf-8")


Call = Callable[..., list[np.ndarray]]  # dense float arrays in, the outputs as dense arrays


class Native:
    """A function of a compiled library, called on numpy arrays (column-major, as CasADi stores them)."""

    def __init__(self, function: ca.Function, library: Path) -> None:
        self._lib = ctypes.CDLL(str(library))
        name = function.name()
        # int name(const double** arg, double** res, casadi_int* iw, double* w, int mem)
        self._call = getattr(self._lib, name)
        self._call.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int]
        self._call.restype = ctypes.c_int
        sizes = [ctypes.c_longlong() for _ in range(4)]  # casadi_int: arg, res, iw, w
        getattr(self._lib, f"{name}_work")(*(ctypes.byref(x) for x in sizes))
        n_arg, n_res, n_iw, n_w = (max(int(x.value), 1) for x in sizes)
        self._iw, self._w = np.zeros(n_iw, dtype=np.int64), np.zeros(n_w)
        self._arg, self._res = (ctypes.c_void_p * n_arg)(), (ctypes.c_void_p * n_res)()
        self._shapes_in = [function.size_in(i) for i in range(function.n_in())]
        self._shapes_out = [function.size_out(i) for i in range(function.n_out())]

    def __call__(self, *inputs: np.ndarray) -> list[np.ndarray]:
        held = [  # column-major, of the input's shape; alive during the call
            np.asfortranarray(np.asarray(x, dtype=float).reshape(shape, order="F"))
            for x, shape in zip(inputs, self._shapes_in, strict=True)
        ]
        outputs = [np.zeros(shape, order="F") for shape in self._shapes_out]
        for i, array in enumerate(held):
            self._arg[i] = array.ctypes.data
        for i, array in enumerate(outputs):
            self._res[i] = array.ctypes.data
        if self._call(self._arg, self._res, self._iw.ctypes.data, self._w.ctypes.data, 0):
            raise RuntimeError("the compiled closed loop failed")
        return outputs


def interpreted(function: ca.Function) -> Call:
    """``function`` in CasADi's interpreter, with the calling convention of :class:`Native`."""
    return lambda *inputs: [np.array(x) for x in function.call(list(inputs))]


def compiled(function: ca.Function, flags: tuple[str, ...] | None = None) -> Call:
    """``function`` from a cached shared library that passes the cache's checks, compiled now (with
    ``flags``, by default :func:`flags_for` its code) if there is none (or it fails them); in CasADi's
    interpreter if there is no C compiler or compiling fails. Its outputs must be dense. The
    library's name keys on the flags: other flags, another library."""
    where = cache.folder()
    if where is None:
        return interpreted(function)
    code = source(function, where)
    flags = flags_for(code) if flags is None else flags
    key = hashlib.sha256("\n".join((code, *flags, importlib.metadata.version("casadi"))).encode())
    library = where / f"{function.name()}-{key.hexdigest()[:20]}.so"
    problem = cache.check(library)
    if not problem:
        return Native(function, library)
    if problem != cache.MISSING:
        notice(f"the cached library {library} {problem}; rebuilding it, not loading it")
    cc = compiler()
    if cc is None:
        notice("no C compiler found (set CC); the compiled backend runs in CasADi's interpreter, slower")
        return interpreted(function)
    try:
        return _build(function, (cc, *flags), code, library)
    except (OSError, subprocess.SubprocessError) as exc:  # a failure or a timeout
        notice(f"compiling the closed loop failed ({exc}); it runs in CasADi's interpreter, slower")
        return interpreted(function)


def _build(function: ca.Function, command: tuple[str, ...], code: str, library: Path) -> Native:
    """Compile ``code`` (``command``: the compiler and its flags) in a temporary folder beside
    ``library`` (the compiler's own temporary files too), record its hash, load what was built, then
    rename the library and its record into place."""
    with cache.scratch(library.parent) as tmp:
        c_file, so_file = tmp / "loop.c", tmp / library.name
        c_file.write_text(code, encoding="utf-8")
        subprocess.run(  # in tmp, by relative names: no path of the temporary folder goes into the library
            [*command, c_file.name, "-o", so_file.name, "-lm"],
            check=True,
            capture_output=True,
            timeout=600,
            cwd=tmp,
            env=dict(os.environ, TMPDIR=str(tmp)),
        )
        record = cache.write_record(so_file)
        native = Native(function, so_file)
        os.replace(so_file, library)
        os.replace(record, cache.record_of(library))
    return native
