"""The dynamics on CasADi symbols: pinforce's hand-written ``compiled/symbolic.py`` against adam-robotics.

For each arm (planar3, the UR5, the Panda, and serial chains of ``--chains`` joints) both build
forward dynamics q̈(q, q̇, τ) of the fixed-base model (1) on SX symbols:

- ``ours``: :class:`pinforce.compiled.symbolic.SymbolicRobot`, Featherstone's ABA from the
  Pinocchio model's parameters; M(q) = ∂²T/∂q̇² of its kinetic energy, G(q) by RNEA;
- ``adam``: adam-robotics' ``KinDynComputations`` from the URDF, with the base held at the
  identity and at rest: M = CRBA's joint block, h = RNEA's joint rows (q̇, gravity), and
  q̈ = M⁻¹ (τ − h) by ``ca.solve`` (CasADi's symbolic QR); ``adam_ldl`` the same by
  ``ca.ldl`` / ``ca.ldl_solve`` (LDLᵀ). adam's own ``aba`` is floating-base only (a free base).

Measured, per arm and side, interleaved over ``--rounds`` rounds (the median reported):

- ``build_s``: the expressions and the CasADi Function (cse on, as pinforce's step);
- ``compile_s``: CasADi's C generation and the C compiler at pinforce's flags (codegen.FLAGS)
  of the function mapped over ``--batch`` states, into an empty temporary folder
  (both the median of ``--compiles`` attempts);
- ``compiled_us`` / ``interpreted_us``: µs per evaluation, one call over the batch divided by it
  (the compiled library through ctypes, and CasADi's interpreter), against one ``pin.aba``
  per state in a Python loop (``aba_us``);
- ``ulps_qdd`` / ``ulps_M`` / ``ulps_G``: the largest difference from ``pin.aba``, ``pin.crba``
  and ``pin.computeGeneralizedGravity`` over ``--states`` seeded random states, in units of
  eps · max|x| of Pinocchio's value at that state.

adam-robotics is not a dependency of pinforce. Without it this prints how to install it and
exits 0. With it (beside pinforce's own environment, e.g. on PYTHONPATH):

    python benchmarks/bench_symbolic.py [--quick] [--json out.json]
"""

from __future__ import annotations

import argparse
import importlib.metadata
import importlib.util
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import pinocchio as pin

from pinforce.compiled.codegen import FLAGS, Native, compiler
from pinforce.compiled.symbolic import SymbolicRobot
from pinforce.robot.catalog import load_arm
from pinforce.robot.model import Robot

ARMS = ("planar3", "ur5", "panda")
SIDES = ("ours", "adam", "adam_ldl")
SKIP = (
    "bench_symbolic: skipped: adam-robotics is not importable. It is not a dependency of pinforce; "
    "to measure it, install it beside pinforce's environment, e.g. "
    "`pip install --target DIR --no-deps adam-robotics urdfdom-py array-api-compat prettytable liecasadi` "
    "(its other needs, casadi numpy scipy lxml pyyaml wcwidth, come with pinforce) and run with "
    "PYTHONPATH=DIR"
)
EPS = float(np.finfo(float).eps)


def chain_urdf(n: int) -> str:
    """A serial chain of ``n`` revolute joints (axes z, y, y, repeated), each link 0.15 m along z,
    1 kg, its centre of mass half way, 0.01 kg·m² about each axis; the frame ``tip`` at the end."""
    axes = ("0 0 1", "0 1 0", "0 1 0")
    inertia = '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>'
    parts = [f'<robot name="chain{n}"><link name="base"/>']
    for i in range(n):
        parent = "base" if i == 0 else f"link{i - 1}"
        z = 0.0 if i == 0 else 0.15
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="link{i}"/>'
            f'<origin xyz="0 0 {z}"/><axis xyz="{axes[i % 3]}"/>'
            '<limit lower="-3.14" upper="3.14" effort="100" velocity="3"/></joint>'
            f'<link name="link{i}"><inertial><origin xyz="0 0 0.075"/><mass value="1"/>{inertia}'
            "</inertial></link>"
        )
    parts.append(
        f'<joint name="tip_joint" type="fixed"><parent link="link{n - 1}"/><child link="tip"/>'
        '<origin xyz="0 0 0.15"/></joint><link name="tip"/></robot>'
    )
    return "".join(parts)


def load(name: str, folder: Path) -> Robot:
    """A catalogue arm, or ``chain<n>``: :func:`chain_urdf` written into ``folder``."""
    if not name.startswith("chain"):
        return load_arm(name)
    path = folder / f"{name}.urdf"
    path.write_text(chain_urdf(int(name[len("chain") :])), encoding="utf-8")
    return Robot.from_urdf(path, "tip")


def adam_importable() -> bool:
    """Whether ``adam.casadi`` imports (adam-robotics and its own dependencies)."""
    if importlib.util.find_spec("adam") is None:
        return False
    try:
        import adam.casadi  # noqa: F401
    except ImportError:
        return False
    return True


def adam_urdf(robot: Robot, folder: Path) -> str:
    """The robot's URDF for adam: its locked joints (all at 0 here) made fixed, since adam fails on
    a prismatic joint left out of its joint list (the Panda's fingers). Written into ``folder``."""
    assert robot.source is not None
    locked = dict(robot.source.locked_joints)
    if any(value != 0.0 for value in locked.values()):
        raise ValueError(f"{robot.name}: a joint locked away from 0 would need its origin moved")
    tree = ET.parse(robot.source.urdf)
    for joint in tree.getroot().iter("joint"):
        if joint.get("name") in locked:
            joint.set("type", "fixed")
            for child in [c for c in joint if c.tag in ("axis", "limit", "mimic", "dynamics")]:
                joint.remove(child)
    path = folder / f"{robot.name}.urdf"
    path.write_text(ET.tostring(tree.getroot(), encoding="unicode"), encoding="utf-8")
    return str(path)


def symbolic(robot: Robot, side: str, folder: Path) -> tuple[ca.Function, ca.Function, float]:
    """(q, q̇, τ) → q̈ and q → (M, G) on SX, and the seconds to build the first."""
    n = robot.n
    q, v, tau = ca.SX.sym("q", n), ca.SX.sym("v", n), ca.SX.sym("tau", n)
    start = time.perf_counter()
    if side == "ours":
        model = SymbolicRobot(robot)
        kin = model.kinematics(q)
        qdd, T = model.forward_dynamics(kin, v, tau)
        fd = ca.Function("fd_ours", [q, v, tau], [qdd], {"cse": True})
        built = time.perf_counter() - start
        M, G = ca.hessian(T, v)[0], model.gravity_torque(kin)
        return fd, ca.Function("mg_ours", [q, v], [M, G]), built
    import urdf_parser_py.xml_reflection.core as urdf_xml
    from adam.casadi import KinDynComputations

    urdf_xml.on_error = lambda message: None  # the Panda's own <dynamics> attributes (D, K, mu_*)
    names = [robot.model.names[i] for i in range(1, robot.model.njoints)]
    gravity = np.concatenate((np.array(robot.model.gravity.linear), np.zeros(3)))
    kd = KinDynComputations(adam_urdf(robot, folder), names, gravity=gravity)
    H, rest = ca.DM.eye(4), ca.DM.zeros(6)
    M = kd.mass_matrix(H, q)[6:, 6:]
    h = kd.bias_force(H, q, rest, v)[6:]
    if side == "adam":
        qdd = ca.solve(M, tau - h)  # CasADi's symbolic QR
    else:
        qdd = ca.ldl_solve(tau - h, *ca.ldl(M))  # LDLᵀ of the symmetric M
    fd = ca.Function(f"fd_{side}", [q, v, tau], [qdd], {"cse": True})
    built = time.perf_counter() - start
    return fd, ca.Function(f"mg_{side}", [q, v], [M, kd.gravity_term(H, q)[6:]]), built


def compile_mapped(fd: ca.Function, batch: int, folder: Path, cc: str) -> tuple[Native, float]:
    """``fd`` mapped over ``batch`` states, generated as C and compiled in ``folder``; the seconds."""
    mapped = fd.map(batch, "serial")
    name = mapped.name()
    start = time.perf_counter()
    gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    gen.add(mapped)
    gen.generate(str(folder) + os.sep)
    subprocess.run(
        [cc, *FLAGS, f"{name}.c", "-o", f"{name}.so", "-lm"], check=True, capture_output=True, cwd=folder
    )
    seconds = time.perf_counter() - start
    return Native(mapped, folder / f"{name}.so"), seconds


def states(robot: Robot, count: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``count`` seeded states (n, count): q within the limits (clipped to ±π), q̇ in ±2 rad/s,
    τ = G(q) + 5 N·m normal draws."""
    rng = np.random.default_rng(seed)
    lower, upper = robot.position_limits
    lower, upper = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    q = rng.uniform(lower, upper, size=(count, robot.n)).T
    v = rng.uniform(-2.0, 2.0, size=(robot.n, count))
    data = robot.model.createData()
    G = np.column_stack([pin.computeGeneralizedGravity(robot.model, data, q[:, k]) for k in range(count)])
    return q, v, G + 5.0 * rng.standard_normal((robot.n, count))


def _ulps(ours: np.ndarray, reference: np.ndarray) -> float:
    return float(np.max(np.abs(ours - reference)) / (EPS * max(np.max(np.abs(reference)), EPS)))


def agreement(robot: Robot, qdd: np.ndarray, mg: ca.Function, x: tuple[np.ndarray, ...]) -> dict[str, float]:
    """The largest difference from Pinocchio over the states, in ulps of its magnitude per state."""
    model, data = robot.model, robot.model.createData()
    worst = {"ulps_qdd": 0.0, "ulps_M": 0.0, "ulps_G": 0.0}
    for k in range(x[0].shape[1]):
        q, v, tau = (a[:, k] for a in x)
        M, G = (np.array(a) for a in mg(q, v))
        Mp = pin.crba(model, data, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        errors = (
            _ulps(qdd[:, k], pin.aba(model, data, q, v, tau)),
            _ulps(M, Mp),
            _ulps(G.ravel(), pin.computeGeneralizedGravity(model, data, q)),
        )
        for key, error in zip(worst, errors, strict=True):
            worst[key] = max(worst[key], error)
    return worst


def _per_eval_us(call: Any, batch: int) -> float:
    start = time.perf_counter()
    call()
    return (time.perf_counter() - start) / batch * 1e6


def measure_arm(name: str, settings: argparse.Namespace, cc: str | None) -> dict[str, Any]:
    """The measurements of one arm, both sides interleaved round by round."""
    with tempfile.TemporaryDirectory() as tmp:
        return _measure(load(name, Path(tmp)), settings, cc)


def _measure(robot: Robot, settings: argparse.Namespace, cc: str | None) -> dict[str, Any]:
    x = states(robot, settings.batch, seed=22)
    model, data = robot.model, robot.model.createData()
    result: dict[str, Any] = {"n": robot.n}
    timers: dict[str, Any] = {
        "aba_us": lambda: [pin.aba(model, data, *(a[:, k] for a in x)) for k in range(settings.batch)]
    }
    with tempfile.TemporaryDirectory() as tmp:
        built: dict[str, list[float]] = {side: [] for side in SIDES}
        compiles: dict[str, list[float]] = {side: [] for side in SIDES}
        functions: dict[str, tuple[ca.Function, ca.Function]] = {}
        natives: dict[str, Native] = {}
        for attempt in range(settings.compiles):  # interleaved too, each into a folder of its own
            for side in SIDES:
                folder = Path(tmp) / f"{side}-{attempt}"
                folder.mkdir()
                fd, mg, seconds = symbolic(robot, side, folder)
                functions[side] = fd, mg
                built[side].append(seconds)
                if cc is not None:
                    natives[side], seconds = compile_mapped(fd, settings.batch, folder, cc)
                    compiles[side].append(seconds)
        for side in SIDES:
            fd, mg = functions[side]
            mapped = fd.map(settings.batch, "serial")
            row: dict[str, Any] = {"build_s": statistics.median(built[side])}
            row["instructions"] = int(fd.n_instructions())
            timers[f"{side}.interpreted_us"] = lambda m=mapped: m(*x)
            qdd = np.array(mapped(*x))
            if side in natives:
                row["compile_s"] = statistics.median(compiles[side])
                timers[f"{side}.compiled_us"] = lambda f=natives[side]: f(*x)
                qdd = natives[side](*x)[0]
            row.update(agreement(robot, qdd, mg, tuple(a[:, : settings.states] for a in x)))
            result[side] = row
        samples: dict[str, list[float]] = {key: [] for key in timers}
        for _ in range(settings.rounds):  # interleaved: each round times every variant once
            for key, timer in timers.items():
                samples[key].append(_per_eval_us(timer, settings.batch))
    for key, values in samples.items():
        side, _, what = key.rpartition(".")
        (result[side] if side else result)[what] = statistics.median(values)
    for side in SIDES[1:]:
        for what in ("compiled_us", "interpreted_us", "compile_s", "build_s"):
            if what in result["ours"]:
                ratio = result[side][what] / result["ours"][what]
                result[f"{side}_over_ours_{what.rsplit('_', 1)[0]}"] = ratio
    for side in SIDES:
        for what in ("compiled_us", "interpreted_us"):
            if what in result[side]:
                result[side][f"{what[:-3]}_over_aba"] = result[side][what] / result["aba_us"]
    return result


def machine() -> dict[str, Any]:
    """What the numbers were measured on (no host name, no paths)."""
    cpu = platform.processor() or platform.machine()
    try:
        text = Path("/proc/cpuinfo").read_text()
        cpu = next(
            (ln.split(":", 1)[1].strip() for ln in text.splitlines() if ln.startswith("model name")), cpu
        )
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "python": platform.python_version(),
        "casadi": importlib.metadata.version("casadi"),
        "adam_robotics": importlib.metadata.version("adam-robotics"),
        "pinocchio": pin.__version__,
        "compiler_flags": " ".join(FLAGS),
    }


def report(results: dict[str, Any]) -> None:
    m = results["machine"]
    print(f"machine: {m['cpu']} ({m['cpu_count']} CPUs), load average {m['load_average']}")
    print(f"casadi {m['casadi']}, adam-robotics {m['adam_robotics']}, pinocchio {m['pinocchio']}")
    header = f"{'arm':8} {'side':8} {'build s':>8} {'compile s':>9} {'C µs':>7} {'interp µs':>9}"
    print(header + f" {'C/aba':>6} {'instr':>6} {'ulps q̈':>7} {'ulps M':>7} {'ulps G':>7}")
    for name, arm in results["arms"].items():
        for side in SIDES:
            r = arm[side]
            print(
                f"{name:8} {side:8} {r['build_s']:8.3f} {r.get('compile_s', float('nan')):9.2f} "
                f"{r.get('compiled_us', float('nan')):7.2f} {r['interpreted_us']:9.2f} "
                f"{r.get('compiled_over_aba', float('nan')):6.2f} {r['instructions']:6d} "
                f"{r['ulps_qdd']:7.1f} {r['ulps_M']:7.1f} {r['ulps_G']:7.1f}"
            )
        print(f"{name:8} aba {arm['aba_us']:.2f} µs")
        for side in SIDES[1:]:
            key = f"{side}_over_ours_"
            ratios = ", ".join(f"{k[len(key) :]} {v:.2f}" for k, v in arm.items() if k.startswith(key))
            print(f"{name:8} {side}/ours: {ratios}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="planar3 only, few rounds (for the test)")
    parser.add_argument("--chains", type=int, nargs="*", default=[12], help="serial chains of n joints too")
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--batch", type=int, default=200, help="states per call (and per timing)")
    parser.add_argument("--states", type=int, default=200, help="states checked against Pinocchio")
    parser.add_argument("--compiles", type=int, default=3, help="builds and compiles per side (median)")
    parser.add_argument("--json", type=Path, help="write the results here")
    settings = parser.parse_args(argv)
    if not adam_importable():
        print(SKIP)
        return 0
    arms = ("planar3",) if settings.quick else (*ARMS, *(f"chain{n}" for n in settings.chains))
    if settings.quick:
        settings.rounds, settings.batch, settings.states, settings.compiles = 3, 20, 20, 1
    settings.states = min(settings.states, settings.batch)
    cc = compiler()
    if cc is None:
        print("bench_symbolic: no C compiler (set CC): the compiled columns are left out")
    results = {"machine": machine(), "arms": {name: measure_arm(name, settings, cc) for name in arms}}
    results["machine"]["load_average_after"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    report(results)
    if settings.json is not None:
        settings.json.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
