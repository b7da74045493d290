"""Scenario files (TOML): every key and value checked at load, in this one layer.

A scenario names a robot, a trajectory, a controller, an environment and the
simulation settings. The [trajectory], [controller] and [environment] tables
each name a ``type`` (a registered name or ``"module:Class"``, importable from the
scenario's folder) and hold that type's own keys; a key that another type of the
same kind declares is allowed and unused, so that ``--set controller.type=...``
works on one file. Relative paths are relative to the scenario file. What needs
the robot (gain shapes, reach) is checked when the run is built.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pinforce.control import CONTROLLERS, nullspace, uncertainty
from pinforce.errors import PinforceError, ScenarioError
from pinforce.monitoring import keys as monitoring
from pinforce.monitoring.estimators import ESTIMATORS
from pinforce.registry import Registry
from pinforce.robot.axes import valid_axes
from pinforce.robot.catalog import EXAMPLE_ROBOT_DATA, example_robot_data_file
from pinforce.scenario import sections
from pinforce.scenario.folder import check_name
from pinforce.scenario.toml import read_toml, set_dotted
from pinforce.schema import Params, check_table
from pinforce.simulation.simulate import steps_of
from pinforce.world.environments import ENVIRONMENTS
from pinforce.world.trajectories import TRAJECTORIES, oriented

TOP_LEVEL = (
    "name",
    "description",
    "robot",
    "trajectory",
    "controller",
    "environment",
    "simulation",
    "uncertainty",
    *monitoring.TABLES,
)
DEFAULT_TYPES = {"trajectory": "circle", "controller": "robust", "environment": "wall"}
KINDS: dict[str, Registry[Any]] = {
    "trajectory": TRAJECTORIES,
    "controller": CONTROLLERS,
    "environment": ENVIRONMENTS,
}
SUBTABLES = {"controller": ("nullspace",), "trajectory": ("orientation",)}


@dataclass(frozen=True)
class Typed:
    """A [trajectory], [controller] or [environment] table: its type as written, the class, its values."""

    name: str
    cls: Any  # a subclass of the kind's base class
    params: Params


@dataclass
class Scenario:
    """A checked scenario; ``path`` is the file it came from, ``overrides`` what was set on top of it,
    ``urdf_text`` the URDF of ``robot.urdf`` when the file is not at hand."""

    name: str
    robot: Params
    trajectory: Typed
    controller: Typed
    nullspace: Params
    environment: Typed
    simulation: Params
    uncertainty: Params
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

    @property
    def folder(self) -> Path:
        return self.path.parent

    def resolve(self, relative: str) -> Path:
        """A path from the file, relative to the scenario's folder; ``example-robot-data:PATH`` is
        PATH in the installed example-robot-data's robots folder (a :class:`ScenarioError` if it
        has no such file), so that a scenario on one of its robots holds no machine's path."""
        if relative.startswith(EXAMPLE_ROBOT_DATA):
            return example_robot_data_path(relative)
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


def load_scenario(
    path: str | Path, environment: str | None = None, overrides: dict[str, Any] | None = None
) -> Scenario:
    """Read and check a scenario file.

    ``environment`` overrides ``[environment] type``; ``overrides`` set dotted keys
    (``{"controller.Kp": [400, 600]}``) before checking, so an unknown key is refused.
    """
    path = Path(path)
    table = read_toml(path, "scenario file", ScenarioError)
    overrides = dict(overrides or {})
    if environment is not None:
        overrides["environment.type"] = environment
    try:
        for key, value in overrides.items():
            set_dotted(table, key, value)
        scenario = parse_scenario(table, path)
    except ScenarioError as exc:
        raise ScenarioError(f"scenario {path}: {exc}") from None
    scenario.overrides = overrides
    return scenario


def parse_scenario(table: dict[str, Any], path: str | Path) -> Scenario:
    """Check a scenario given as a TOML table, as if read from ``path`` (for relative paths).

    The sweep uses it for a base scenario with overrides; unknown keys and
    unknown types are refused as in :func:`load_scenario`.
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
    controller = _typed(tables["controller"], "controller", path.parent)
    scenario = Scenario(
        name=check_name(table.get("name", path.stem), "scenario name"),
        description=table.get("description", ""),
        robot=sections.check_robot(tables["robot"]),
        trajectory=_typed(tables["trajectory"], "trajectory", path.parent),
        controller=controller,
        nullspace=check_table(
            nullspace.KEYS, _table(tables["controller"], "nullspace", "controller."), "controller.nullspace"
        ),
        environment=_typed(tables["environment"], "environment", path.parent),
        orientation=check_table(
            oriented.KEYS,
            _table(tables["trajectory"], "orientation", "trajectory."),
            "trajectory.orientation",
        ),
        simulation=check_table(sections.SIMULATION, tables["simulation"], "simulation"),
        uncertainty=check_table(uncertainty.KEYS, tables["uncertainty"], "uncertainty"),
        monitor=check_table(monitoring.MONITOR, tables["monitor"], "monitor"),
        passivity=check_table(monitoring.PASSIVITY, tables["passivity"], "passivity"),
        adaptation=check_table(monitoring.ADAPTATION, tables["adaptation"], "adaptation"),
        path=path,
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


def _typed(table: dict[str, Any], kind: str, folder: Path) -> Typed:
    """The type a table names, and its keys checked against the type's declaration."""
    registry = KINDS[kind]
    name = table.get("type", DEFAULT_TYPES[kind])
    if not isinstance(name, str):
        raise ScenarioError(f"{kind}.type must be a string, got {name!r}")
    cls = registry.get(name, search=[folder])
    others = frozenset(k.name for other_name, other in registry if other is not cls for k in other.KEYS)
    rest = {k: v for k, v in table.items() if k != "type"}
    params = check_table(cls.KEYS, rest, kind, tolerated=others, subtables=SUBTABLES.get(kind, ()))
    cls.check_params(params)
    return Typed(name, cls, params)


def _check_across(s: Scenario) -> None:
    """The checks that span keys or tables."""
    r, sim, u = s.robot, s.simulation, s.uncertainty
    if bool(r.urdf) == bool(r.name):
        raise ScenarioError(
            "[robot] needs exactly one of 'urdf' (a URDF file) and 'name' (an example-robot-data arm)"
            if not r.urdf
            else "[robot] has both 'urdf' and 'name'; keep one"
        )
    if r.urdf and not r.end_effector:
        raise ScenarioError("missing key 'robot.end_effector' (a robot given by urdf needs its frame)")
    if r.urdf.startswith(EXAMPLE_ROBOT_DATA):
        example_robot_data_path(r.urdf)  # refused at load, not when the run is built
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
