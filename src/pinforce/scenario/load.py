"""Scenario files (TOML): every key and value checked at load, in this one layer.

A scenario names a robot, a trajectory, a controller, an environment and the
simulation settings. The [trajectory], [controller], [environment] and [plant] tables
each name a ``type`` (a registered name or ``"module:Class"``, importable from the
scenario's folder) and hold that type's own keys. A key that the chosen type does not
read but another type of the same kind declares (a registered one, or a plug-in type
the file names) is allowed, so that ``--set controller.type=...`` works on one file,
and never silent: it is listed in ``Scenario.ignored`` (and the run's summary), and
a run of a file loaded by :func:`load_scenario` warns of it in one line
(:func:`warn_ignored`, once the run is built). A key that no type of the kind declares
is refused. Relative paths are relative to the scenario file. What needs the robot
(gain shapes, reach) is checked when the run is built.
"""

from __future__ import annotations

import copy
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pinforce.control import nullspace, uncertainty
from pinforce.errors import PinforceError, ScenarioError
from pinforce.monitoring import keys as monitoring
from pinforce.monitoring.estimators import ESTIMATORS
from pinforce.robot.axes import valid_axes
from pinforce.robot.catalog import EXAMPLE_ROBOT_DATA, example_robot_data_file
from pinforce.robot.packages import PACKAGE, package_file
from pinforce.scenario import sections
from pinforce.scenario.folder import check_name
from pinforce.scenario.toml import read_toml, set_dotted
from pinforce.scenario.typed import (
    KINDS,
    IgnoredKeyWarning,
    Typed,
    named_types,
    typed,
)
from pinforce.schema import Params, check_table
from pinforce.simulation.simulate import steps_of
from pinforce.world.trajectories import oriented

TOP_LEVEL = (
    "name",
    "description",
    "robot",
    "trajectory",
    "controller",
    "environment",
    "plant",
    "simulation",
    "uncertainty",
    *monitoring.TABLES,
)


@dataclass
class Scenario:
    """A checked scenario; ``path`` is the file it came from, ``overrides`` what was set on top of it,
    ``urdf_text`` the URDF of ``robot.urdf`` when the file is not at hand, ``ignored`` the keys
    the chosen types do not read, each with the types of its kind that would."""

    name: str
    robot: Params
    trajectory: Typed
    controller: Typed
    nullspace: Params
    environment: Typed
    simulation: Params
    uncertainty: Params
    plant: Typed  # where the torques go (pinforce.plants); "pinforce", its own, by default
    orientation: Params = field(
        default_factory=lambda: check_table(oriented.KEYS, {}, "trajectory.orientation")
    )
    monitor: Params = field(default_factory=lambda: check_table(monitoring.MONITOR, {}, "monitor"))
    passivity: Params = field(default_factory=lambda: check_table(monitoring.PASSIVITY, {}, "passivity"))
    adaptation: Params = field(default_factory=lambda: check_table(monitoring.ADAPTATION, {}, "adaptation"))
    description: str = ""
    path: Path = Path("scenario.toml")
    overrides: dict[str, Any] = field(default_factory=dict)
    urdf_text: str | None = None  # the URDF itself, when it travels without its file (a sweep's task)
    ignored: dict[str, list[str]] = field(default_factory=dict)  # "controller.K" -> ["robust", ...]
    warn_ignored: bool = False  # building the run warns of ``ignored``: a file's does, not a sweep's runs

    @property
    def folder(self) -> Path:
        return self.path.parent

    def resolve(self, relative: str) -> Path:
        """A path from the file, relative to the scenario's folder; ``example-robot-data:PATH`` is
        PATH in the installed example-robot-data's robots folder (a :class:`ScenarioError` if it
        has no such file), and ``package://PKG/PATH`` is PATH in the installed package PKG
        (:mod:`pinforce.robot.packages`): a scenario on one of their robots holds no machine's path."""
        if relative.startswith(EXAMPLE_ROBOT_DATA):
            return example_robot_data_path(relative)
        if relative.startswith(PACKAGE):
            return installed_package_path(relative)
        p = Path(relative).expanduser()
        return p if p.is_absolute() else (self.folder / p)


def example_robot_data_path(written: str) -> Path:
    """The file ``example-robot-data:PATH`` names in the installed example-robot-data; a one-line
    :class:`ScenarioError` if it has none."""
    found = example_robot_data_file(written[len(EXAMPLE_ROBOT_DATA) :])
    if found is None:
        raise ScenarioError(
            f"'{written}' is not a file of the installed example-robot-data; give a path under its "
            "robots folder, e.g. 'example-robot-data:kinova_description/robots/kinova.urdf'"
        )
    return found[0]


def installed_package_path(written: str) -> Path:
    """The file ``package://PKG/PATH`` names in an installed package; a one-line :class:`ScenarioError`
    if PKG is not installed or has no such file."""
    try:
        return package_file(written)
    except PinforceError as exc:
        raise ScenarioError(f"robot.urdf {exc}") from None


def load_scenario(
    path: str | Path, environment: str | None = None, overrides: dict[str, Any] | None = None
) -> Scenario:
    """Read and check a scenario file.

    ``environment`` overrides ``[environment] type``; ``overrides`` set dotted keys
    (``{"controller.Kp": [400, 600]}``) before checking, so an unknown key is refused.
    """
    path = Path(path)
    table = read_toml(path, "scenario file", ScenarioError)
    written = copy.deepcopy(table)
    overrides = dict(overrides or {})
    if environment is not None:
        overrides["environment.type"] = environment
    try:
        for key, value in overrides.items():
            set_dotted(table, key, value)
        scenario = parse_scenario(table, path, written=written)
    except ScenarioError as exc:
        raise ScenarioError(f"scenario {path}: {exc}") from None
    scenario.overrides = overrides
    scenario.warn_ignored = True
    return scenario


def warn_ignored(scenario: Scenario) -> None:
    """One :class:`IgnoredKeyWarning` line naming the keys the chosen types do not read, and which
    types would, if the scenario was loaded from its file (:func:`load_scenario`) and has any.
    The run's builder calls it once every check has passed, so that a refused run says one line."""
    if scenario.warn_ignored and scenario.ignored:
        warnings.warn(
            f"scenario {scenario.path}: {describe_ignored(scenario)}", IgnoredKeyWarning, stacklevel=3
        )


def describe_ignored(scenario: Scenario) -> str:
    """One line: the keys the chosen types do not read, and which types would."""
    return "ignored, as the chosen types do not read them: " + "; ".join(ignored_keys(scenario).values())


def ignored_keys(scenario: Scenario) -> dict[str, str]:
    """Each key the chosen types do not read, and what it is: "controller.K (read by 'robust', not by
    'pd')"."""
    chosen = {
        "controller": scenario.controller,
        "environment": scenario.environment,
        "trajectory": scenario.trajectory,
        "plant": scenario.plant,
    }
    return {
        key: f"{key} (read by {', '.join(repr(r) for r in readers)}, "
        f"not by {chosen[key.partition('.')[0]].name!r})"
        for key, readers in scenario.ignored.items()
    }


def parse_scenario(
    table: dict[str, Any], path: str | Path, written: Mapping[str, Any] | None = None
) -> Scenario:
    """Check a scenario given as a TOML table, as if read from ``path`` (for relative paths).

    The sweep uses it for a base scenario with overrides; unknown keys and
    unknown types are refused as in :func:`load_scenario`. ``written`` is the table
    as its file has it, before overrides: the types it names declare keys too
    (a key of the file's plug-in law, once ``controller.type`` is set to another).
    """
    path = Path(path)
    table = copy.deepcopy(table)
    for key in table:
        if key not in TOP_LEVEL:
            raise ScenarioError(
                f"unknown key '{key}'; the keys allowed at the top level are: {', '.join(TOP_LEVEL)}"
            )
    for key in ("name", "description"):
        if not isinstance(table.get(key, ""), str):
            raise ScenarioError(f"{key} must be a string, got {table[key]!r}")
    for key in ("robot", "trajectory", "controller", "environment"):
        if key not in table:
            raise ScenarioError(f"missing table [{key}]")
    tables = {key: _table(table, key) for key in TOP_LEVEL[2:]}
    named = {kind: named_types(kind, table, written) for kind in KINDS}
    ignored: dict[str, list[str]] = {}
    controller = typed(tables["controller"], "controller", path.parent, named, ignored)
    trajectory = typed(tables["trajectory"], "trajectory", path.parent, named, ignored)
    environment = typed(tables["environment"], "environment", path.parent, named, ignored)
    plant = typed(tables["plant"], "plant", path.parent, named, ignored)
    scenario = Scenario(
        name=check_name(table.get("name", path.stem), "scenario name"),
        description=table.get("description", ""),
        robot=sections.check_robot(tables["robot"]),
        trajectory=trajectory,
        controller=controller,
        nullspace=check_table(
            nullspace.KEYS, _table(tables["controller"], "nullspace", "controller."), "controller.nullspace"
        ),
        environment=environment,
        orientation=check_table(
            oriented.KEYS,
            _table(tables["trajectory"], "orientation", "trajectory."),
            "trajectory.orientation",
        ),
        simulation=check_table(sections.SIMULATION, tables["simulation"], "simulation"),
        uncertainty=check_table(uncertainty.KEYS, tables["uncertainty"], "uncertainty"),
        plant=plant,
        monitor=check_table(monitoring.MONITOR, tables["monitor"], "monitor"),
        passivity=check_table(monitoring.PASSIVITY, tables["passivity"], "passivity"),
        adaptation=check_table(monitoring.ADAPTATION, tables["adaptation"], "adaptation"),
        path=path,
        ignored=ignored,
    )
    if "orientation" in tables["trajectory"] and not scenario.robot.rotation_axes:
        raise ScenarioError(
            "[trajectory.orientation] is the tool's orientation of a pose task; set robot.rotation_axes "
            "(e.g. 'xyz') or remove the table"
        )
    _check_across(scenario)
    return scenario


def _table(table: dict[str, Any], key: str, prefix: str = "") -> dict[str, Any]:
    value = table.get(key, {})
    if not isinstance(value, dict):
        raise ScenarioError(f"{prefix}{key} must be a table [{prefix}{key}], got {value!r}")
    return value


def _check_across(s: Scenario) -> None:
    """The checks that span keys or tables."""
    r, sim, u = s.robot, s.simulation, s.uncertainty
    given = [key for key in ("urdf", "name", "mjcf") if r[key]]
    if len(given) != 1:
        raise ScenarioError(
            "[robot] needs exactly one of 'urdf' (a URDF file), 'name' (an arm of the catalogue) and "
            "'mjcf' (a MuJoCo scene)"
            if not given
            else f"[robot] has {'both ' if len(given) == 2 else ''}{' and '.join(repr(k) for k in given)}; "
            "keep one"
        )
    if (r.urdf or r.mjcf) and not r.end_effector:
        raise ScenarioError(f"missing key 'robot.end_effector' (a robot given by {given[0]} needs its frame)")
    if r.urdf.startswith((EXAMPLE_ROBOT_DATA, PACKAGE)):
        s.resolve(r.urdf)  # refused at load, not when the run is built
    for key, example in (("task_axes", "'xz'"), ("rotation_axes", "'xyz'")):
        axes = r[key]
        if axes and not valid_axes(axes):
            raise ScenarioError(
                f"robot.{key} '{axes}' is not valid; use distinct letters among x, y, z, e.g. {example}"
            )
    if r.rotation_axes and r.task_axes not in ("", "xyz"):
        raise ScenarioError(
            f"a pose task (robot.rotation_axes '{r.rotation_axes}') needs the whole position: set "
            f"robot.task_axes = 'xyz' (it is '{r.task_axes}')"
        )

    try:
        steps_of(sim.duration, sim.dt, "simulation.duration")
        if sim.control_period > sim.duration:
            raise ScenarioError(
                f"simulation.control_period {sim.control_period:g} s is longer than the run "
                f"({sim.duration:g} s): the law would be sampled once"
            )
        if sim.control_period > 0.0:
            steps_of(sim.control_period, sim.dt, "simulation.control_period")
    except PinforceError as exc:
        raise ScenarioError(str(exc)) from None
    if u.use_effort_limits and u.torque_limit > 0.0:
        raise ScenarioError("give uncertainty.torque_limit or use_effort_limits, not both")
    if (u.noise_q > 0.0 or u.noise_v > 0.0 or u.delay_steps > 0) and sim.control_period <= 0.0:
        raise ScenarioError(
            "measurement noise and delay act at control instants; set simulation.control_period > 0"
        )
    _check_monitoring(s)


def _check_monitoring(s: Scenario) -> None:
    """[monitor], [passivity] and [adaptation]: sampled, and the adaptation on the monitor's estimate."""
    on = [name for name in monitoring.TABLES if getattr(s, name).enabled]
    if on and s.simulation.control_period <= 0.0:
        raise ScenarioError(
            f"[{on[0]}] acts at control instants; set simulation.control_period > 0 (e.g. = simulation.dt)"
        )
    if s.adaptation.enabled and not s.monitor.enabled:
        raise ScenarioError("[adaptation] schedules the gains on the monitor's estimate; set monitor.enabled")
    if s.monitor.enabled and s.monitor.estimator != "auto":
        ESTIMATORS.get(s.monitor.estimator, search=[s.folder])
