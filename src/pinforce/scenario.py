"""Scenario files (TOML): load and validate every key (:mod:`pinforce.assembly` builds the run).

A scenario names a robot (a URDF or an example-robot-data name, end-effector
frame, task axes, start posture), a trajectory, the gains of law (8) (and the
optional null-space posture term), an environment and the simulation settings.
Relative paths are relative to the scenario file. See
``examples/scenarios/paper.toml`` for every key with its meaning, and
``examples/scenarios/ur5_table.toml`` for the 3-D keys.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.assembly import CONTROLLERS
from pinforce.errors import ScenarioError
from pinforce.overrides import read_toml, set_dotted
from pinforce.simulation import INTEGRATORS

ENVIRONMENTS = ("wall", "plane", "paper-model", "none")
TRAJECTORIES = ("circle", "circle3d", "segment")
Gain = Any  # a scalar, a per-axis list or a matrix; shapes are checked by RobustGains


@dataclass
class RobotSpec:
    urdf: str = ""  # a URDF file, or:
    name: str = ""  # an arm of example-robot-data (see `pinforce robots`)
    end_effector: str = ""  # required with urdf; the catalogue's frame by default with name
    task_axes: str = ""  # "xyz" by default with urdf; the catalogue's with name
    start_posture: list[float] = field(default_factory=list)  # IK seed [rad]; zeros if empty
    package_dirs: list[str] = field(default_factory=list)  # extra folders for package:// meshes
    ik_max_iterations: int = 500


@dataclass
class TrajectorySpec:
    type: str = "circle"  # circle (2-D) | circle3d | segment
    center: list[float] = field(default_factory=lambda: [0.0, 0.0])  # [m]
    radius: float = 0.76  # [m]
    normal: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])  # circle3d: the plane's normal
    start: list[float] = field(default_factory=list)  # segment: first point [m]
    end: list[float] = field(default_factory=list)  # segment: last point [m]
    start_angle_deg: float = 0.0
    sweep_deg: float = 180.0
    duration: float = 1.0  # [s]


@dataclass
class NullspaceSpec:
    enabled: bool = False
    posture: list[float] = field(default_factory=list)  # q_posture [rad]; the start configuration if empty
    Kp: Gain = 0.0  # [N·m/rad], scalar, per joint or n x n
    Kv: Gain = 0.0  # [N·m·s/rad]


@dataclass
class ImpedanceSpec:
    inertia: Gain = 1.0  # Md [kg]; Kp and Kv are the target stiffness Kd and damping Dd
    force_feedback: bool = True  # measure F (sensor model) to shape the inertia in contact


@dataclass
class SlidingModeSpec:
    eta: Gain = 10.0  # switching amplitude [N]
    boundary_layer: float = 0.0  # φ [m/s]; 0 for sign(s)


@dataclass
class ForcePositionSpec:
    force_setpoint: float = 5.0  # Fd [N]
    force_gain: float = 9.0  # kf [-]
    normal_damping: float = 100.0  # Dn [N·s/m]


@dataclass
class ControllerSpec:
    type: str = "robust"
    Kp: Gain = None
    Kv: Gain = None
    Lambda: Gain = None
    K: float = 0.0
    C: Gain = 1.0
    nullspace: NullspaceSpec = field(default_factory=NullspaceSpec)
    impedance: ImpedanceSpec = field(default_factory=ImpedanceSpec)
    sliding_mode: SlidingModeSpec = field(default_factory=SlidingModeSpec)
    force_position: ForcePositionSpec = field(default_factory=ForcePositionSpec)


@dataclass
class WallSpec:
    depth: float = 0.05  # [m] the reference lies this far beyond the wall surface
    damping: float = 5.0  # [N·s/m]
    friction: float = 0.0  # Coulomb coefficient μ [-]; 0: frictionless
    slip_velocity: float = 0.01  # [m/s] regularisation of friction


@dataclass
class PlaneSpec:
    point: list[float] = field(default_factory=list)  # a point of the surface [m]
    normal: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])  # out of the solid
    depth: float = 0.005  # [m] the reference lies this far beyond the surface
    damping: float = 5.0  # [N·s/m]
    friction: float = 0.0  # Coulomb coefficient μ [-]; 0: frictionless
    slip_velocity: float = 0.01  # [m/s] regularisation of friction


@dataclass
class EnvironmentSpec:
    type: str = "wall"
    Ke: Gain = 0.0
    delta_Ke: Gain = 0.0
    wall: WallSpec = field(default_factory=WallSpec)
    plane: PlaneSpec = field(default_factory=PlaneSpec)


@dataclass
class SimulationSpec:
    duration: float = 1.5  # [s]
    dt: float = 5e-4  # [s]
    integrator: str = "rk4"
    control_period: float = 0.0  # [s]; 0 for a continuous-time law
    max_joint_speed: float = 100.0  # [rad/s]; beyond counts as divergence
    allow_unstable: bool = False


@dataclass
class UncertaintySpec:
    mass_scale: float = 1.0  # the controller's model: link masses and inertias x this
    torque_limit: float = 0.0  # [N·m] on every joint; 0 for none
    use_effort_limits: bool = False  # clip at the URDF's effort limits
    noise_q: float = 0.0  # std of the noise on measured q [rad]
    noise_v: float = 0.0  # std of the noise on measured q̇ [rad/s]
    delay_steps: int = 0  # measurement delay [control periods]
    seed: int = 0  # seed of the measurement noise


@dataclass
class Scenario:
    """A validated scenario; ``path`` is the file it came from, ``overrides`` what was set on top of it."""

    name: str
    robot: RobotSpec
    trajectory: TrajectorySpec
    controller: ControllerSpec
    environment: EnvironmentSpec
    simulation: SimulationSpec = field(default_factory=SimulationSpec)
    uncertainty: UncertaintySpec = field(default_factory=UncertaintySpec)
    description: str = ""
    path: Path = Path(".")
    overrides: dict[str, Any] = field(default_factory=dict)

    def resolve(self, relative: str) -> Path:
        """A path from the file, relative to the scenario's folder."""
        p = Path(relative).expanduser()
        return p if p.is_absolute() else (self.path.parent / p)


_NUMBER = (int, float)


def _check_value(value: Any, annotation: Any, where: str) -> Any:
    """Check one value against a field's annotation; ints are accepted for floats."""
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, _NUMBER):
            raise ScenarioError(f"{where} must be a number, got {value!r}")
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{where} must be a whole number, got {value!r}")
        return value
    if annotation == list[str]:
        if not isinstance(value, list) or any(not isinstance(x, str) for x in value):
            raise ScenarioError(f"{where} must be a list of strings, got {value!r}")
        return list(value)
    if annotation is bool:
        if not isinstance(value, bool):
            raise ScenarioError(f"{where} must be true or false, got {value!r}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ScenarioError(f"{where} must be a string, got {value!r}")
        return value
    if annotation == list[float]:
        if not isinstance(value, list) or any(
            isinstance(x, bool) or not isinstance(x, _NUMBER) for x in value
        ):
            raise ScenarioError(f"{where} must be a list of numbers, got {value!r}")
        return [float(x) for x in value]
    if annotation is Gain:
        try:
            return np.asarray(value, dtype=float).tolist()
        except (TypeError, ValueError):
            raise ScenarioError(
                f"{where} must be a number, a list of numbers or a matrix, got {value!r}"
            ) from None
    if dataclasses.is_dataclass(annotation):
        if not isinstance(value, dict):
            raise ScenarioError(f"{where} must be a table [{where}], got {value!r}")
        return _parse(annotation, value, where)
    raise AssertionError(f"unhandled annotation {annotation}")  # pragma: no cover


def _parse(cls: Any, table: dict[str, Any], where: str) -> Any:
    """Build dataclass ``cls`` from a TOML table, refusing unknown and missing keys."""
    import typing

    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name not in ("path", "overrides")}
    prefix = f"{where}." if where else ""
    place = f"in [{where}]" if where else "at the top level"
    for key in table:
        if key not in fields:
            raise ScenarioError(
                f"unknown key '{prefix}{key}'; the keys allowed {place} are: {', '.join(fields)}"
            )
    values = {}
    for name, f in fields.items():
        if name in table:
            values[name] = _check_value(table[name], hints[name], prefix + name)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ScenarioError(f"missing key '{prefix}{name}'")
    return cls(**values)


def load_scenario(
    path: str | Path, environment: str | None = None, overrides: dict[str, Any] | None = None
) -> Scenario:
    """Read and validate a scenario file.

    ``environment`` overrides ``[environment] type``; ``overrides`` set dotted keys
    (``{"controller.Kp": [400, 600]}``) before validation, so an unknown key is refused.
    """
    path = Path(path)
    table = read_toml(path, "scenario file", ScenarioError)
    table.setdefault("name", path.stem)
    try:
        for key, value in (overrides or {}).items():
            set_dotted(table, key, value)
        scenario: Scenario = _parse(Scenario, table, "")
    except ScenarioError as exc:
        raise ScenarioError(f"scenario {path}: {exc}") from None
    scenario.path = path
    scenario.overrides = dict(overrides or {})
    if environment is not None:
        scenario.environment.type = environment
    _check_choices(scenario)
    return scenario


def _check_choices(s: Scenario) -> None:
    r = s.robot
    if bool(r.urdf) == bool(r.name):
        raise ScenarioError(
            "[robot] needs exactly one of 'urdf' (a URDF file) and 'name' (an example-robot-data arm)"
            if not r.urdf
            else "[robot] has both 'urdf' and 'name'; keep one"
        )
    if r.urdf and not r.end_effector:
        raise ScenarioError("missing key 'robot.end_effector' (a robot given by urdf needs its frame)")
    if r.ik_max_iterations < 1:
        raise ScenarioError(f"robot.ik_max_iterations must be >= 1, got {r.ik_max_iterations}")
    if s.trajectory.type not in TRAJECTORIES:
        raise ScenarioError(
            f"unknown trajectory type '{s.trajectory.type}'; known: {', '.join(TRAJECTORIES)}"
        )
    if s.controller.type not in CONTROLLERS:
        raise ScenarioError(f"unknown controller type '{s.controller.type}'; known: {', '.join(CONTROLLERS)}")
    if s.environment.type not in ENVIRONMENTS:
        raise ScenarioError(
            f"unknown environment type '{s.environment.type}'; known: {', '.join(ENVIRONMENTS)}"
        )
    if s.simulation.integrator not in INTEGRATORS:
        raise ScenarioError(
            f"unknown integrator '{s.simulation.integrator}'; known: {', '.join(INTEGRATORS)}"
        )
    for name in ("Kp", "Kv", "Lambda"):
        if getattr(s.controller, name) is None:
            raise ScenarioError(f"missing key 'controller.{name}'")
    if s.environment.wall.depth < 0.0:
        raise ScenarioError(f"environment.wall.depth must be >= 0, got {s.environment.wall.depth}")
    if s.environment.plane.depth < 0.0:
        raise ScenarioError(f"environment.plane.depth must be >= 0, got {s.environment.plane.depth}")
    for name, surface in (("wall", s.environment.wall), ("plane", s.environment.plane)):
        if not surface.friction >= 0.0:
            raise ScenarioError(f"environment.{name}.friction must be >= 0 (0: none), got {surface.friction}")
        if not surface.slip_velocity > 0.0:
            raise ScenarioError(
                f"environment.{name}.slip_velocity must be > 0 [m/s], got {surface.slip_velocity}"
            )
    if s.environment.type == "plane" and not s.environment.plane.point:
        raise ScenarioError("missing key 'environment.plane.point' (a point of the wall's surface)")


def parse_scenario(table: dict[str, Any], path: str | Path) -> Scenario:
    """Validate a scenario given as a TOML table, as if read from ``path`` (for relative paths).

    The sweep uses it for a base scenario with overrides; unknown keys and
    unknown types are refused as in :func:`load_scenario`.
    """
    path = Path(path)
    table = dict(table)
    table.setdefault("name", path.stem)
    scenario: Scenario = _parse(Scenario, table, "")
    scenario.path = path
    _check_choices(scenario)
    return scenario
