"""The commands on what pinforce ships: ``pinforce examples DIR`` and ``pinforce demo [FLAGS]``.

``pinforce run NAME`` and ``pinforce sweep NAME`` find shipped files by name through
:func:`pinforce.shipped.find`; these two write the files out and run the demo.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pinforce.cli.exits import EXIT_OK


def examples(args: argparse.Namespace) -> int:
    """``pinforce examples DIR``: write the shipped examples/ and robots/ into DIR, to edit and run."""
    from pinforce.shipped import write_examples

    written = write_examples(args.dir)
    paper = args.dir / "examples" / "scenarios" / "paper.toml"
    print(f"{len(written)} files in {args.dir}; run one with: pinforce run {paper}")
    return EXIT_OK


def demo(args: argparse.Namespace) -> int:
    """``pinforce demo [FLAGS]``: what ``make demo`` runs, examples/circle_track.py with FLAGS."""
    from pinforce.demo import run_demo

    return run_demo(args.flags)


def _new_folder(text: str) -> Path:
    if not text.strip():
        raise argparse.ArgumentTypeError("the folder is empty; give a path")
    return Path(text)


def add_shipped_commands(commands: Any, command: Callable[[str, Any, str], argparse.ArgumentParser]) -> None:
    """Add ``examples`` and ``demo`` to the subcommands ``commands`` (``command`` adds one)."""
    sub = command("examples", examples, "write the shipped scenarios, sweeps and arms into DIR, to edit")
    sub.add_argument("dir", type=_new_folder, help="a new or empty folder")
    # The demo's flags are circle_track.py's own (pinforce demo --help): with '+' as its only
    # prefix, this parser takes every '--flag' as one of them.
    about = "run the paper's demo, as make demo does (e.g. pinforce demo --no-viewer)"
    sub = commands.add_parser("demo", help=about, description=about, prefix_chars="+")
    sub.add_argument("flags", nargs="*", help="circle_track.py's flags (see pinforce demo --help)")
    sub.set_defaults(handler=demo)
