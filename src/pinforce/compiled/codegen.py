"""C code of a CasADi function, compiled once and cached by a hash of the code.

The function's C source (CasADi's code generator) is compiled with the C compiler
(``$CC``, else ``cc`` or ``gcc``) at ``-O3``, never ``-march=native``, into a shared
library named by the SHA-256 of the source, the flags and CasADi's version, in the
cache folder: ``$PINFORCE_CACHE_DIR``, else ``$XDG_CACHE_HOME/pinforce``, else
``~/.cache/pinforce``. A second use of the same code loads the library. Without a
compiler (or if compiling fails) the function runs in CasADi's interpreter, with a
one-line notice.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import casadi as ca

FLAGS = ("-O3", "-fPIC", "-shared")
_notified: set[str] = set()


def cache_dir() -> Path:
    """Where compiled libraries are kept (see the module)."""
    if os.environ.get("PINFORCE_CACHE_DIR"):
        return Path(os.environ["PINFORCE_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pinforce"


def compiler() -> str | None:
    """The C compiler to use, or None if there is none."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return name
    return None


def notice(message: str) -> None:
    """Say ``message`` once per process on stderr, one line."""
    if message not in _notified:
        _notified.add(message)
        print(f"pinforce: {message}", file=sys.stderr)


def source(function: ca.Function) -> str:
    """The C source of ``function`` and what it calls."""
    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
        gen.add(function)
        gen.generate(tmp + os.sep)
        return (Path(tmp) / f"{function.name()}.c").read_text()


def compiled(function: ca.Function) -> ca.Function:
    """``function`` from a cached shared library, compiled now if it is not cached yet; the
    function itself (CasADi's interpreter) if there is no C compiler or compiling fails."""
    code = source(function)
    digest = hashlib.sha256(
        "\n".join((code, *FLAGS, importlib.metadata.version("casadi"))).encode()
    ).hexdigest()[:20]
    library = cache_dir() / f"{function.name()}-{digest}.so"
    if not library.exists():
        cc = compiler()
        if cc is None:
            notice("no C compiler found (set CC); the compiled backend runs in CasADi's interpreter, slower")
            return function
        try:
            _build(cc, code, library)
        except (OSError, subprocess.CalledProcessError) as exc:
            notice(f"compiling the closed loop failed ({exc}); it runs in CasADi's interpreter, slower")
            return function
    return ca.external(function.name(), str(library))


def _build(cc: str, code: str, library: Path) -> None:
    """Compile ``code`` into ``library``, atomically (a temporary file in the same folder, renamed)."""
    library.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=library.parent) as tmp:
        c_file, so_file = Path(tmp) / "loop.c", Path(tmp) / library.name
        c_file.write_text(code)
        subprocess.run(
            [cc, *FLAGS, str(c_file), "-o", str(so_file), "-lm"], check=True, capture_output=True, timeout=600
        )
        os.replace(so_file, library)
