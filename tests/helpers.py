"""What the tests share: paths of the repository, a small TOML writer, and the one-line error check.

Imported as ``helpers`` (``pythonpath = ["tests"]`` in pyproject.toml); fixtures live in conftest.py.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
PLANAR3 = ROOT / "robots" / "planar3" / "planar3.urdf"
PAPER = ROOT / "examples" / "scenarios" / "paper.toml"
UR5_POSE = ROOT / "examples" / "scenarios" / "ur5_table_pose.toml"  # a pose task: position and orientation
# The UR5 pose task's first 0.4 s, its tool turning 22 degrees (yaw -90 to -30 degrees, tilt to 20 degrees
# over 1 s) while the tool lags by up to 1.5 degrees: R_d and R differ, and R_d moves. The soft rotation
# gains ur5_table_pose had before its retuning keep the lag visible (with its own, 500 and 20, 0.46 degrees).
POSE_TURN = {
    "simulation.duration": 0.4,
    "trajectory.duration": 1.0,
    "trajectory.orientation.turn": True,
    "trajectory.orientation.end_yaw_deg": -30.0,
    "trajectory.orientation.end_tilt_deg": 20.0,
    "controller.Kp_rot": 60.0,
    "controller.Kv_rot": 6.0,
}
KINOVA = next(  # an arm of example-robot-data that is not in the catalogue; None if not installed
    Path(sys.prefix).glob(
        "lib/python*/site-packages/cmeel.prefix/share/example-robot-data/robots/"
        "kinova_description/robots/kinova.urdf"
    ),
    None,
)

# summary.json's condition (10) on the paper's scenario: the contract's holds and margin, and per block
PAPER_CONDITION_10 = {
    "holds": True,
    "margin": 180.0,
    "eigenvalues": [180.0, 350.0],
    "margin_rot": None,
    "kv_min": 200.0,
    "kv_rot_min": None,
}

# A sweep of six short runs: a 2 x 2 grid and two Monte-Carlo samples.
TINY_SWEEP = f"""
name = "tiny"
scenario = "{PAPER.as_posix()}"
seed = 11
[base]
"simulation.duration" = 0.1
"simulation.control_period" = 1e-3
[[part]]
name = "grid"
[part.grid]
"controller.type" = ["robust", "pd"]
"environment.delta_Ke" = [0.0, 200.0]
[[part]]
name = "noise"
samples = 2
[part.base]
"uncertainty.noise_q" = 1e-4
[part.random]
"uncertainty.mass_scale" = {{uniform = [0.8, 1.2]}}
"""


EPS = float(np.finfo(float).eps)


def ulps(*magnitudes: Any, n: float = 8.0) -> float:
    """An absolute tolerance of ``n`` units in the last place of the operands' magnitude: n · eps · max|x|.

    For a result that is exactly zero in exact arithmetic, such as F·n for a force built tangential to n,
    the rounding error of each term is a few eps of that term: pass the terms (or their magnitude), never a
    bare 1e-15, which holds on one CPU's libm and not on another's (tests/test_tolerances.py checks).
    """
    return (
        n
        * EPS
        * max(
            (float(np.max(np.abs(np.asarray(m, dtype=float)), initial=0.0)) for m in magnitudes), default=0.0
        )
    )


def random_configurations(count: int, n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, size=(count, n))


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)


def dump_toml(table: dict[str, Any], prefix: str = "") -> str:
    """A small TOML writer for scenario tables (scalars, lists, nested tables)."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in table.items() if not isinstance(v, dict)]
    for k, v in table.items():
        if isinstance(v, dict):
            lines += ["", f"[{prefix}{k}]", dump_toml(v, f"{prefix}{k}.")]
    return "\n".join(lines)


def paper_table() -> dict[str, Any]:
    table = tomllib.loads(PAPER.read_text())
    table["robot"]["urdf"] = str(PLANAR3)
    return table


def assert_one_line_error(proc: subprocess.CompletedProcess[str], *fragments: str) -> None:
    """Exit status 2, one line on stderr holding every fragment, no traceback."""
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    print(lines)
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    for fragment in fragments:
        assert fragment in lines[0]


@contextmanager
def benchmarks_importable() -> Iterator[None]:
    """benchmarks/ on sys.path meanwhile: its scripts import as modules, and each other."""
    folder = str(ROOT / "benchmarks")
    sys.path.insert(0, folder)
    try:
        yield
    finally:
        sys.path.remove(folder)
