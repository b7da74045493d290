"""A sweep's runs: the spec expanded into self-contained tasks, one per run.

Reproducible: Monte-Carlo draws come from ``SeedSequence([seed, part])`` and each
run's noise seed from ``SeedSequence([seed, run])``, so the same spec gives the
same runs, whatever the executor. Runs may break the law's preconditions
(``simulation.allow_unstable`` is true unless the spec says otherwise): measuring
what happens then is what sweeps are for.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.errors import PinforceError, ScenarioError, SweepError
from pinforce.scenario.load import Scenario, ignored_keys, parse_scenario
from pinforce.scenario.toml import read_toml, set_dotted
from pinforce.scenario.typed import IgnoredKeyWarning
from pinforce.study.spec import SweepSpec, spec_error


@dataclass(frozen=True)
class RunTask:
    """What a worker needs for one run: a full scenario table, where it came from, and its URDF's text.

    A task is self-contained: a worker on another machine builds the run without the
    scenario's folder (meshes are not needed to simulate; arms by name come with the
    installed packages). A type named ``module:Class`` must be importable there: install
    it on the workers (an entry point, or a package)."""

    index: int
    part: str
    params: dict[str, Any]
    table: dict[str, Any]
    scenario_path: str
    divergence_error_m: float
    # the scenario's URDF, so that a worker needs no file of the user's; an MJCF scene's text keys
    # the run (a changed scene is run again on --resume), the worker reading the scene's files
    urdf_text: str | None = None

    def scenario(self) -> Scenario:
        """The run's checked scenario, carrying its URDF's text."""
        scenario = parse_scenario(self.table, self.scenario_path)
        scenario.urdf_text = self.urdf_text
        return scenario

    @property
    def key(self) -> str:
        """A hash of everything that decides the run's outcome: ``--resume`` skips runs whose key is done."""
        text = json.dumps(
            [self.table, self.scenario_path, self.divergence_error_m, self.urdf_text], sort_keys=True
        )
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _draw(rng: np.random.Generator, kind: str, args: list[Any]) -> Any:
    if kind == "uniform":
        return float(rng.uniform(args[0], args[1]))
    if kind == "normal":
        return float(rng.normal(args[0], args[1]))
    return args[int(rng.integers(len(args)))]


def run_seed(seed: int, index: int) -> int:
    """The seed of run ``index``'s measurement noise, from the spec's seed."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def expand(spec: SweepSpec) -> list[RunTask]:
    """Every run of the spec, validated (a bad override raises :class:`SweepError` naming it).

    A key that the spec sets but a run's chosen type does not read (another type of its kind does) is
    one warning line for the whole sweep (:class:`~pinforce.scenario.typed.IgnoredKeyWarning`), naming
    the parts where it changes nothing: a grid axis over it would otherwise repeat one run under other
    names. The base scenario's own keys of other types (law (8)'s gains in a sweep over laws) are not
    warned of; each run lists them in its summary."""
    base_table = read_toml(spec.scenario, f"sweep {spec.path}: base scenario", SweepError)
    ignored: dict[str, dict[str, None]] = {}  # "controller.Kp (read by ...)" -> the parts, in order
    tasks: list[RunTask] = []
    texts: dict[Path, str] = {}
    for p_index, part in enumerate(spec.parts):
        rng = np.random.default_rng(np.random.SeedSequence([spec.seed, 1000 + p_index]))
        axes = list(part.grid)
        for point in _product([part.grid[k] for k in axes]):
            for _ in range(part.samples):
                params = dict(zip(axes, point, strict=True))
                params.update({k: _draw(rng, kind, args) for k, (kind, args) in part.random.items()})
                index = len(tasks)
                table = copy.deepcopy(base_table)
                set_dotted(table, "uncertainty.seed", run_seed(spec.seed, index))
                set_dotted(table, "simulation.allow_unstable", True)  # a sweep measures beyond (10)
                for key, value in (*spec.base.items(), *part.base.items(), *params.items()):
                    try:
                        set_dotted(table, key, value)
                    except ScenarioError as exc:
                        raise spec_error(spec.path, f"part '{part.name}': {exc}") from None
                try:
                    scenario = parse_scenario(table, spec.scenario)
                    for key, what in ignored_keys(scenario).items():
                        if key in (*spec.base, *part.base, *params):
                            ignored.setdefault(what, {})[part.name] = None
                    model_file = scenario.robot.urdf or scenario.robot.mjcf
                    text = _urdf_text(scenario.resolve(model_file), texts) if model_file else None
                except PinforceError as exc:
                    raise spec_error(
                        spec.path, f"part '{part.name}', run {index} ({describe_params(params)}): {exc}"
                    ) from None
                tasks.append(
                    RunTask(
                        index, part.name, params, table, str(spec.scenario), spec.divergence_error_m, text
                    )
                )
    for what, parts in ignored.items():
        warnings.warn(
            f"sweep {spec.path}, part {', '.join(parts)}: {what} is set but changes nothing",
            IgnoredKeyWarning,
            stacklevel=2,
        )
    return tasks


def _urdf_text(path: Path, texts: dict[Path, str]) -> str:
    """The text of a URDF file (or MJCF scene), read once per sweep."""
    if path not in texts:
        try:
            texts[path] = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise PinforceError(
                f"cannot read {'MJCF' if path.suffix == '.xml' else 'URDF'} {path}: {exc}"
            ) from None
    return texts[path]


def _product(lists: list[list[Any]]) -> Iterator[tuple[Any, ...]]:
    return itertools.product(*lists)


def describe_params(params: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in params.items()) or "base"
