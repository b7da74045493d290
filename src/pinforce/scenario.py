"""Scenario files (TOML): load, validate every key, and build the objects of a run.

A scenario names a robot (URDF, end-effector frame, task axes, start posture),
a trajectory, the gains of law (8), an environment and the simulation settings.
Relative paths are relative to the scenario file. See
``examples/scenarios/paper.toml`` for every key with its meaning.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.assembly import CONTROLLERS, build_controller
from pinforce.environments import CircularWall, Environment, FreeSpace, PaperForceModel
from pinforce.errors import PinforceError, ScenarioError, UnstableGains
from pinforce.gains import Condition10, RobustGains, condition_10
from pinforce.ik import solve_position_ik
from pinforce.lyapunov import Lyapunov
from pinforce.robot import Robot
from pinforce.simulation import INTEGRATORS, ClosedLoop

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ENVIRONMENTS = ("wall", "paper-model", "none")
Gain = Any  # a scalar, a per-axis list or a matrix; shapes are checked by RobustGains


@dataclass
class RobotSpec:
    urdf: str
    end_effector: str
    task_axes: str = "xyz"
    start_posture: list[float] = field(default_factory=list)  # IK seed [rad]; zeros if empty


@dataclass
class TrajectorySpec:
    type: str = "circle"
    center: list[float] = field(default_factory=lambda: [0.0, 0.0])  # [m]
    radius: float = 0.76  # [m]
    start_angle_deg: float = 0.0
    sweep_deg: float = 180.0
    duration: float = 1.0  # [s]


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
    impedance: ImpedanceSpec = field(default_factory=ImpedanceSpec)
    sliding_mode: SlidingModeSpec = field(default_factory=SlidingModeSpec)
    force_position: ForcePositionSpec = field(default_factory=ForcePositionSpec)


@dataclass
class WallSpec:
    depth: float = 0.05  # [m] the reference lies this far beyond the wall surface
    damping: float = 5.0  # [N·s/m]


@dataclass
class EnvironmentSpec:
    type: str = "wall"
    Ke: Gain = 0.0
    delta_Ke: Gain = 0.0
    wall: WallSpec = field(default_factory=WallSpec)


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
    """A validated scenario; ``path`` is the file it came from."""

    name: str
    robot: RobotSpec
    trajectory: TrajectorySpec
    controller: ControllerSpec
    environment: EnvironmentSpec
    simulation: SimulationSpec = field(default_factory=SimulationSpec)
    uncertainty: UncertaintySpec = field(default_factory=UncertaintySpec)
    description: str = ""
    path: Path = Path(".")

    def resolve(self, relative: str) -> Path:
        """A path from the file, relative to the scenario's folder."""
        p = Path(relative).expanduser()
        return p if p.is_absolute() else (self.path.parent / p)


@dataclass
class Setup:
    """Everything a run needs, built from a scenario."""

    scenario: Scenario
    robot: Robot
    loop: ClosedLoop
    q0: np.ndarray
    condition: Condition10
    lyapunov: Lyapunov

    @property
    def environment(self) -> Environment:
        return self.loop.environment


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
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name != "path"}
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


def load_scenario(path: str | Path, environment: str | None = None) -> Scenario:
    """Read and validate a scenario file; ``environment`` overrides ``[environment] type``."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    try:
        table = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"scenario {path} is not valid TOML: {exc}") from None
    table.setdefault("name", path.stem)
    try:
        scenario: Scenario = _parse(Scenario, table, "")
    except ScenarioError as exc:
        raise ScenarioError(f"scenario {path}: {exc}") from None
    scenario.path = path
    if environment is not None:
        scenario.environment.type = environment
    _check_choices(scenario)
    return scenario


def _check_choices(s: Scenario) -> None:
    if s.trajectory.type != "circle":
        raise ScenarioError(f"unknown trajectory type '{s.trajectory.type}'; known: circle")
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


def build(scenario: Scenario, allow_unstable: bool = False) -> Setup:
    """Load the robot, build trajectory, controller and environment, check (10), solve the start posture.

    Raises :class:`UnstableGains` if condition (10) is broken, unless allowed here
    or by ``simulation.allow_unstable``.
    """
    from pinforce.trajectory import CircleArc

    rs, ts, es = scenario.robot, scenario.trajectory, scenario.environment
    robot = Robot.from_urdf(scenario.resolve(rs.urdf), rs.end_effector, rs.task_axes)
    p = robot.p
    if ts.type == "circle" and p != 2:
        raise PinforceError(
            f"a circle trajectory needs a 2-axis task space, but task_axes is '{rs.task_axes}'"
        )
    c = scenario.controller
    gains = RobustGains.from_values(p, c.Kp, c.Kv, c.Lambda, c.K, c.C)
    environment: Environment
    radius = ts.radius
    if es.type == "paper-model":
        environment = PaperForceModel(es.Ke, es.delta_Ke, p)
    elif es.type == "wall":
        environment = CircularWall(ts.center, ts.radius, es.Ke, es.delta_Ke, es.wall.damping)
        radius = ts.radius + es.wall.depth
    else:
        environment = FreeSpace(p)
    condition = condition_10(gains.Kp, gains.Kv, environment.Ke, environment.delta_Ke)
    if not condition.holds and not (allow_unstable or scenario.simulation.allow_unstable):
        raise UnstableGains(f"{condition.describe()}; raise Kp or pass --allow-unstable to run anyway")
    trajectory = CircleArc(
        ts.center, radius, math.radians(ts.start_angle_deg), math.radians(ts.sweep_deg), ts.duration
    )
    seed = np.array(rs.start_posture) if rs.start_posture else np.zeros(robot.model.nq)
    if seed.shape != (robot.model.nq,):
        raise ScenarioError(
            f"robot.start_posture has {seed.size} entries; the robot has {robot.model.nq} joint coordinates"
        )
    q0 = solve_position_ik(robot, trajectory.sample(0.0).Xd, seed)
    controller = build_controller(scenario, robot, environment, gains)
    loop = ClosedLoop(robot, controller, environment, trajectory)
    return Setup(scenario, robot, loop, q0, condition, Lyapunov(gains, environment))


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
