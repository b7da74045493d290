"""``pinforce demo`` and ``python -m pinforce.demo``: what ``make demo`` runs, from an installed
pinforce as from a checkout.

It runs the shipped ``examples/circle_track.py`` (the paper's Section 4 under law (8),
with the viewer) with the flags given, e.g. ``pinforce demo --no-viewer --out DIR``:
the script itself, not a copy of it, so that the demo and the example never drift apart.
Its exit status is the script's (0 done, 1 diverged, 2 bad input, 130/143 signals).
"""

from __future__ import annotations

import runpy
import sys
from collections.abc import Sequence

from pinforce.shipped import root

SCRIPT = "examples/circle_track.py"


def run_demo(flags: Sequence[str] = ()) -> int:
    """Run the demo script with ``flags`` as its command line; its exit status."""
    script = root() / SCRIPT
    argv = sys.argv
    sys.argv = [str(script), *flags]  # the script's argparse reads its flags here
    try:
        runpy.run_path(str(script), run_name="__main__")
    except SystemExit as exc:
        if exc.code is None or isinstance(exc.code, int):
            return int(exc.code or 0)
        print(exc.code, file=sys.stderr)
        return 1
    finally:
        sys.argv = argv
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(run_demo(sys.argv[1:]))
