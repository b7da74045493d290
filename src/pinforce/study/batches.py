"""A sweep's runs on the compiled backend: grouped by what they share, one build and one compiled
closed loop per group, each run's numbers an input (:mod:`pinforce.compiled.run`).

Two runs are in one group when their tables differ only in the numbers a compiled form
takes as inputs (the gains of law (8) or PD, the stiffness and surface coefficients of
an environment) and in the noise seed. A worker builds a group's scenario once (robot,
pressed reference, start posture by IK, the compiled loop) and, for each of its runs,
only that run's law and environment from their tables. Rows are those of
:func:`pinforce.study.executors.execute`, from the same metrics.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pinforce.compiled.codegen import notice
from pinforce.compiled.run import CompiledRun, unsupported
from pinforce.context import ControllerContext, TrajectoryContext
from pinforce.control.base import CONTROLLERS
from pinforce.control.uncertainty import scaled_model
from pinforce.errors import PinforceError
from pinforce.registry import Registry
from pinforce.scenario.build import Setup, build, build_environment, build_law, decorate, with_model
from pinforce.scenario.load import Scenario
from pinforce.scenario.run import OWN_PLANT, explain_divergence
from pinforce.simulation.loop import ClosedLoop
from pinforce.simulation.metrics import run_metrics
from pinforce.study.plugins import guarded
from pinforce.study.tasks import RunTask
from pinforce.world.environments.base import ENVIRONMENTS

REGISTRIES: dict[str, Registry[Any]] = {"controller": CONTROLLERS, "environment": ENVIRONMENTS}
MAX_BATCH = 64  # runs per job: few enough that the progress bar moves and the workers share the load


@dataclass(frozen=True)
class Job:
    """Runs a worker executes together: on the compiled backend (one group), or one on the Python path."""

    tasks: tuple[RunTask, ...]
    compiled: bool
    group: str = ""  # the runs' group_key, if the planner knows it


def group_key(task: RunTask) -> str:
    """What a run shares with the others of its group: its table without the compiled inputs and the seed."""
    table = dict(task.table)  # the sections it changes are copied, the others shared
    for section, registry in REGISTRIES.items():
        values = table.get(section, {})
        left_out = _parameter_keys(registry, values.get("type", ""), Path(task.scenario_path).parent)
        table[section] = {k: v for k, v in values.items() if k not in left_out}
    table["uncertainty"] = {k: v for k, v in table.get("uncertainty", {}).items() if k != "seed"}
    text = json.dumps([table, task.scenario_path, task.urdf_text], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _parameter_keys(registry: Registry[Any], name: str, folder: Path) -> tuple[str, ...]:
    """The keys of type ``name``'s table that change only its parameters; none if it is not found
    (then its runs are grouped by their whole table, and its build says what is wrong)."""
    try:
        keys: tuple[str, ...] = registry.get(name, (folder,)).parameter_keys()
    except Exception:
        return ()
    return keys


def python_reason(task: RunTask) -> str:
    """Why the runs of this task's group cannot take the compiled backend ("" if they can, or if its
    build fails: then each run finds out, and a refused one gets the Python path's error row)."""
    try:
        with guarded(task.table):
            return compiled_reason(build(task.scenario(), allow_unstable=True))
    except PinforceError:
        return ""


def compiled_reason(setup: Setup) -> str:
    """Why a built run cannot take the compiled backend ("" if it can): a plant other than pinforce's
    own (the compiled loop integrates that one), or what its loop lacks (:func:`unsupported`)."""
    if setup.scenario.plant.name != OWN_PLANT:
        return f"the plant '{setup.scenario.plant.name}' is driven on the Python path"
    return unsupported(setup.loop)


def plan(tasks: list[RunTask], backend: str | None, workers: int) -> tuple[list[Job], list[str]]:
    """The jobs of a sweep, and the notices to show: ``backend`` None or "compiled" runs each group of
    runs that has a compiled form compiled, and the others on the Python path; "python" every run."""
    if backend == "python":
        return [Job((t,), False) for t in tasks], []
    groups: dict[str, list[RunTask]] = {}
    for task in tasks:
        groups.setdefault(group_key(task), []).append(task)
    reasons = {key: python_reason(runs[0]) for key, runs in groups.items()}
    notices = sorted({reason for reason in reasons.values() if reason})
    jobs: list[Job] = []
    for key, runs in groups.items():
        if reasons[key]:
            jobs.extend(Job((t,), False) for t in runs)
            continue
        size = min(MAX_BATCH, max(1, math.ceil(len(runs) / (4 * workers))))
        jobs.extend(Job(tuple(runs[i : i + size]), True, key) for i in range(0, len(runs), size))
    return jobs, [f"{n}: those runs take the Python path" for n in notices]


class Group:
    """A group's scenario built once in a worker, and its closed loop compiled (see the module)."""

    def __init__(self, task: RunTask) -> None:
        scenario = task.scenario()
        self.setup = build(scenario, allow_unstable=True)
        self.compiled: CompiledRun | None = None
        if not compiled_reason(self.setup):
            try:
                self.compiled = CompiledRun.from_setup(self.setup)
            except PinforceError as exc:  # a plug-in's compute that does not run on symbols
                notice(f"{exc}; its runs take the Python path")
        robot = self.setup.robot
        self.given = scenario.trajectory.cls.from_params(
            scenario.trajectory.params, TrajectoryContext(robot, scenario.folder)
        )
        self.model = scaled_model(robot, 1.0)

    def setup_for(self, scenario: Scenario) -> Setup:
        """The run's own law and environment on the group's robot, reference and start, wrapped as
        :func:`~pinforce.scenario.build.build` wraps them."""
        base, model = self.setup, self.model
        robot, trajectory, q0 = base.robot, base.loop.trajectory, base.q0
        environment = build_environment(scenario, robot, self.given)
        context = ControllerContext(robot, scenario.folder, trajectory, environment, model, q0)
        law, preconditions = build_law(scenario, context)
        controller = decorate(with_model(law, scenario, model, q0), scenario, robot, model, context)
        linear = ClosedLoop(
            robot, with_model(law.linear_part(), scenario, model, q0), environment, trajectory
        )
        loop = ClosedLoop(robot, controller, environment, trajectory)
        return Setup(scenario, robot, loop, q0, preconditions, law.lyapunov(environment), linear)


_groups: dict[str, Group] = {}  # in each worker process: the groups built so far


def execute_compiled(task: RunTask, key: str = "") -> dict[str, Any] | None:
    """The row of one run on the compiled backend (``key``: its :func:`group_key`, if known); None if
    it must take the Python path (a robot that cannot compile, or a run refused while built: the
    Python path gives its error row)."""
    start = time.perf_counter()
    key = key or group_key(task)
    try:
        if key not in _groups:
            _groups[key] = Group(task)
        group = _groups[key]
        if group.compiled is None:
            return None
        setup = group.setup_for(task.scenario())
        result = group.compiled.run(setup.controller, setup.environment, setup.q0, setup.lyapunov)
    except PinforceError:
        return None
    explain_divergence(result, setup)
    row = run_metrics(result, setup, task.divergence_error_m)
    row["message"] = result.message
    row["_wall_time_s"] = time.perf_counter() - start
    return row
