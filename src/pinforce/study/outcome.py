"""What a sweep produced: its rows, and how it ran."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class SweepOutcome:
    """The rows of a sweep (one per finished run, sorted by run index) and how it ran."""

    rows: list[dict[str, Any]]
    total: int
    wall_time_s: float
    executor: str
    workers: int
    out_dir: Path
    interrupted: bool = False
    columns: list[str] = field(default_factory=list)
