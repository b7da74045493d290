"""Sweep specs (TOML): strict parsing, every problem found at load (:mod:`pinforce.study.tasks` expands them).

A spec names a base scenario and one or more ``[[part]]`` tables; each run is
the base scenario with overrides by dotted key (``"environment.delta_Ke"``,
``"controller.type"``). A part's ``grid`` is a product of value lists; its
``random`` table draws ``samples`` values per grid point from distributions.
See ``examples/sweeps/study.toml`` for every key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.errors import PinforceError, SweepError
from pinforce.scenario.folder import check_name
from pinforce.scenario.toml import read_toml
from pinforce.simulation.metrics import METRICS

SPEC_KEYS = ("name", "description", "scenario", "seed", "divergence_error_m", "max_runs", "base", "part")
MAX_RUNS = 100_000  # a spec beyond this many runs is refused unless it raises max_runs
REPORT_KINDS = ("lines", "boundary")
PLOTTED = tuple(m for m in METRICS if m not in ("controller_title", "status", "diverged"))
PART_KEYS = ("name", "title", "base", "grid", "random", "samples", "report")
REPORT_KEYS = ("kind", "x", "y", "series", "metrics", "logx")
DISTRIBUTIONS = ("uniform", "normal", "choice")


@dataclass(frozen=True)
class Part:
    """One block of runs: overrides in ``base``, a grid, random draws, and how to plot it."""

    name: str
    title: str
    base: dict[str, Any]
    grid: dict[str, list[Any]]
    random: dict[str, tuple[str, list[Any]]]
    samples: int
    report: dict[str, Any]


@dataclass(frozen=True)
class SweepSpec:
    name: str
    path: Path
    scenario: Path
    seed: int
    divergence_error_m: float
    base: dict[str, Any]
    parts: list[Part]
    description: str = ""


def spec_error(path: Path, message: str) -> SweepError:
    return SweepError(f"sweep {path}: {message}")


def _check_keys(path: Path, table: dict[str, Any], allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            raise spec_error(path, f"unknown key '{key}' {where}; the keys allowed are: {', '.join(allowed)}")


def _values(path: Path, where: str, key: str, value: Any) -> list[Any]:
    """A grid axis: a non-empty list, or {start, stop, num} for num evenly spaced values."""
    if isinstance(value, list):
        if not value:
            raise spec_error(path, f"{where} '{key}' has an empty range; give at least one value")
        return value
    if isinstance(value, dict):
        _check_keys(path, value, ("start", "stop", "num"), f"in the range of {where} '{key}'")
        try:
            start, stop, num = float(value["start"]), float(value["stop"]), value["num"]
        except (KeyError, TypeError, ValueError):
            message = f"{where} '{key}' range needs numbers start, stop and a whole num"
            raise spec_error(path, message) from None
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise spec_error(path, f"{where} '{key}' has an empty range (num = {num!r}); num must be >= 1")
        return [float(x) for x in np.linspace(start, stop, num)]
    raise spec_error(path, f"{where} '{key}' must be a list of values or {{start, stop, num}}, got {value!r}")


def _distribution(path: Path, where: str, key: str, value: Any) -> tuple[str, list[Any]]:
    if not isinstance(value, dict) or len(value) != 1 or next(iter(value)) not in DISTRIBUTIONS:
        raise spec_error(
            path,
            f"{where} '{key}' must be one of {{uniform = [low, high]}}, {{normal = [mean, std]}}, "
            f"{{choice = [values]}}, got {value!r}",
        )
    kind, args = next(iter(value.items()))
    if not isinstance(args, list) or not args or (kind != "choice" and len(args) != 2):
        needs = "values" if kind == "choice" else "two numbers"
        raise spec_error(path, f"{where} '{key}' {kind} needs {needs}")
    if kind != "choice" and not all(_is_number(a) for a in args):
        raise spec_error(path, f"{where} '{key}' {kind} needs two finite numbers, got {args!r}")
    if kind == "uniform" and not args[0] <= args[1]:
        raise spec_error(path, f"{where} '{key}' has an empty range: uniform low {args[0]} > high {args[1]}")
    if kind == "normal" and not args[1] >= 0:
        raise spec_error(path, f"{where} '{key}' normal needs a standard deviation >= 0, got {args[1]}")
    return kind, args


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check_report(path: Path, report: dict[str, Any], swept: list[str], where: str) -> None:
    """A part's report names a known kind, swept keys and known numeric metrics."""
    _check_keys(path, report, REPORT_KEYS, where)
    kind = report.get("kind", "lines")
    if kind not in REPORT_KINDS:
        raise spec_error(path, f"{where}: kind must be one of {', '.join(REPORT_KINDS)}, got {kind!r}")
    for key in ("x", "y", "series"):
        if key in report and report[key] not in swept:
            known = ", ".join(swept) or "none"
            raise spec_error(
                path, f"{where}: {key} = {report[key]!r} is not a swept key (the part sweeps: {known})"
            )
    unknown = [m for m in report.get("metrics", []) if m not in PLOTTED]
    if not isinstance(report.get("metrics", []), list) or unknown:
        raise spec_error(
            path, f"{where}: unknown metric {unknown or report['metrics']!r}; plottable: {', '.join(PLOTTED)}"
        )
    if not isinstance(report.get("logx", False), bool):
        raise spec_error(path, f"{where}: logx must be true or false")


def _overrides(path: Path, value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise spec_error(path, f"{where} must be a table of dotted keys, got {value!r}")
    return dict(value)


def load_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec; every problem is a :class:`SweepError` of one line."""
    path = Path(path)
    table = read_toml(path, "sweep spec", SweepError)
    _check_keys(path, table, SPEC_KEYS, "at the top level")
    if "scenario" not in table or not isinstance(table["scenario"], str):
        raise spec_error(path, "missing key 'scenario' (the path of the base scenario file)")
    scenario = Path(table["scenario"]).expanduser()
    scenario = scenario if scenario.is_absolute() else path.parent / scenario
    if not scenario.is_file():
        raise spec_error(path, f"base scenario not found: {scenario}")
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise spec_error(path, f"seed must be a whole number >= 0, got {seed!r}")
    div = table.get("divergence_error_m", 0.2)
    if isinstance(div, bool) or not isinstance(div, (int, float)) or not div > 0:
        raise spec_error(path, f"divergence_error_m must be a positive number, got {div!r}")
    raw_parts = table.get("part", [{}])
    if not isinstance(raw_parts, list) or not raw_parts or not all(isinstance(p, dict) for p in raw_parts):
        raise spec_error(path, "give at least one [[part]] table (part must be a list of tables)")
    max_runs = table.get("max_runs", MAX_RUNS)
    if isinstance(max_runs, bool) or not isinstance(max_runs, int) or max_runs < 1:
        raise spec_error(path, f"max_runs must be a whole number >= 1, got {max_runs!r}")
    parts, names = [], set()
    for i, raw in enumerate(raw_parts):
        name = raw.get("name", f"part{i + 1}")
        if not isinstance(name, str) or not isinstance(raw.get("title", ""), str):
            raise spec_error(path, f"[[part]] {i + 1}: name and title must be strings, got {name!r}")
        where = f"in [[part]] '{name}'"
        _check_keys(path, raw, PART_KEYS, where)
        if name in names:
            raise spec_error(path, f"two parts are named '{name}'; give each [[part]] its own name")
        names.add(name)
        grid = {
            k: _values(path, f"{where}: grid key", k, v)
            for k, v in _overrides(path, raw.get("grid", {}), "grid").items()
        }
        rand = {
            k: _distribution(path, f"{where}: random key", k, v)
            for k, v in _overrides(path, raw.get("random", {}), "random").items()
        }
        samples = raw.get("samples", 1)
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise spec_error(path, f"{where}: samples must be a whole number >= 1, got {samples!r}")
        report = _overrides(path, raw.get("report", {}), "report")
        _check_report(path, report, [*grid, *rand], f"in the report of part '{name}'")
        parts.append(
            Part(
                name,
                raw.get("title", name),
                _overrides(path, raw.get("base", {}), "base"),
                grid,
                rand,
                samples,
                report,
            )
        )
    count = sum(math.prod(len(v) for v in part.grid.values()) * part.samples for part in parts)
    if count > max_runs:
        raise spec_error(
            path, f"the spec has {count} runs, more than max_runs = {max_runs}; raise max_runs to run it"
        )
    name = table.get("name", path.stem)
    if not isinstance(name, str):
        raise spec_error(path, f"name must be a string, got {name!r}")
    try:
        check_name(name, "sweep name")
    except PinforceError as exc:
        raise spec_error(path, str(exc)) from None
    return SweepSpec(
        name=name,
        path=path,
        scenario=scenario,
        seed=seed,
        divergence_error_m=float(div),
        base=_overrides(path, table.get("base", {}), "base"),
        parts=parts,
        description=table.get("description", ""),
    )
