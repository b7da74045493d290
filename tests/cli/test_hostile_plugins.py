"""A plug-in's own faults in ``pinforce run``: an error in its constructor or its ``compute``, a
``SystemExit`` of any code or another BaseException, is status 2 and one line naming the plug-in; a
command that is no number (NaN, inf, 1e308) is a divergence, status 1, with the run so far written.

In this process, as tests/cli/test_hostile_input.py does (``main(argv)``, the ``pinforce`` command's
function); the plug-in is one file beside a copy of the paper's scenario.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from helpers import PAPER, PLANAR3
from pinforce.cli.main import main

LAW = '''
import numpy as np
from pinforce import Controller, ControlOutput, Key


class Fed(BaseException):
    """Not an Exception: what a plug-in should never raise."""


class Law(Controller):
    """Gravity compensation for ``good`` evaluations, then the fault that ``fault`` names."""

    title = "a law with a fault"
    KEYS = (Key("fault", "string", "none"), Key("good", "integer", 0), Key("where", "string", "compute"))
    TERMS = ()

    def __init__(self, fault, good):
        self.fault, self.good, self.calls = fault, good, 0

    @classmethod
    def from_params(cls, params, context):
        if params.where == "constructor":
            fail(params.fault)
        return cls(params.fault, params.good)

    def compute(self, state, ref):
        self.calls += 1
        if self.calls > self.good:
            value = {"nan": np.nan, "inf": -np.inf, "huge": 1e308}.get(self.fault)
            if value is None:
                fail(self.fault)
            return ControlOutput(np.full_like(state.G, value), ())
        return ControlOutput(state.G.copy(), ())


def fail(fault):
    if fault == "error":
        raise ZeroDivisionError("the plug-in's own bug")
    if fault.startswith("exit"):
        raise SystemExit(int(fault[4:]))
    if fault == "base":
        raise Fed("fed up")
'''
PLUGIN = "hostile_law_q"  # a module name no other test imports


@pytest.fixture(scope="module")
def scenario(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The paper's scenario on the plug-in law, 0.2 s long: 1600 evaluations of the law by RK4."""
    folder = tmp_path_factory.mktemp("plugins")
    (folder / f"{PLUGIN}.py").write_text(LAW, encoding="utf-8")
    (folder / "planar3.urdf").write_text(PLANAR3.read_text(encoding="utf-8"), encoding="utf-8")
    text = PAPER.read_text(encoding="utf-8").replace("../../robots/planar3/planar3.urdf", "planar3.urdf")
    text = text.replace('type = "robust"', f'type = "{PLUGIN}:Law"')
    for key in ("Kp", "Kv", "Lambda", "K", "C"):  # law (8)'s keys: the plug-in reads none of them
        text = "\n".join(line for line in text.splitlines() if not line.startswith(f"{key} = "))
    path = folder / "faulty.toml"
    path.write_text(text.replace("duration = 1.5", "duration = 0.2"), encoding="utf-8")
    return path


def _run(scenario: Path, out: Path, capsys: pytest.CaptureFixture[str], **keys: object) -> tuple[int, str]:
    sets = [f"--set=controller.{k}={json.dumps(v)}" for k, v in keys.items()]
    try:
        status = main(["run", str(scenario), "--no-viewer", "--out", str(out), *sets])
    except SystemExit as exc:  # what the plug-in raised, if the command let it through
        status = int(exc.code or 0)
    return status, capsys.readouterr().err


FAULTS = {  # --set controller.fault=...: what the line says after the plug-in's name
    "error": "ZeroDivisionError: the plug-in's own bug",
    "exit0": "SystemExit: 0",
    "exit3": "SystemExit: 3",
    "base": "Fed: fed up",
}


@pytest.mark.parametrize("where", ["constructor", "compute", "compute, mid-run"])
@pytest.mark.parametrize("fault", list(FAULTS))
def test_a_plugin_that_raises_is_status_2_naming_it(
    fault: str, where: str, scenario: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Never status 0 (a SystemExit(0)) or 3 (a bug of pinforce's): the plug-in is bad input."""
    good = 1000 if where.endswith("mid-run") else 0  # past the preflight's evaluations (300 or so)
    out = tmp_path / "out"
    status, err = _run(scenario, out, capsys, fault=fault, good=good, where=where.split(",")[0])
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and "Traceback" not in err, err
    method = "from_params" if where == "constructor" else "compute"
    assert f"the plug-in {PLUGIN}:Law failed in {method}: {FAULTS[fault]}" in lines[0], lines[0]
    assert not out.exists()  # a run that failed on bad input leaves no folder


@pytest.mark.parametrize(
    ("fault", "shown"), [("nan", "not finite, U = [nan"), ("inf", "-inf"), ("huge", "1e+308")]
)
@pytest.mark.parametrize("good", [0, 1000])
def test_a_command_that_is_no_number_is_a_divergence_with_the_run_so_far_written(
    fault: str, shown: str, good: int, scenario: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Status 1, not a LinAlgError of the step-size preflight (status 3): the last line names the time and
    the command; summary.json and trajectory.npz hold the samples before it, all finite."""
    out = tmp_path / "out"
    status, err = _run(scenario, out, capsys, fault=fault, good=good)
    last = err.strip().splitlines()[-1]
    assert status == 1 and "Traceback" not in err, err
    assert "simulation diverged at t = " in last and "the law's command" in last and shown in last, last
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["status"] == "diverged" and summary["controller"] == f"{PLUGIN}:Law"
    with np.load(out / "trajectory.npz") as npz:
        assert np.all(np.isfinite(npz["U"])) and np.all(np.isfinite(npz["q"]))
        assert (len(npz["t"]) > 0) == (good > 0)


def test_a_plugin_module_that_exits_on_import_is_status_2(
    scenario: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (scenario.parent / "exits_on_import_q.py").write_text("raise SystemExit(0)\n", encoding="utf-8")
    out = tmp_path / "out"
    argv = [
        "run",
        str(scenario),
        "--no-viewer",
        "--out",
        str(out),
        "--set=controller.type=exits_on_import_q:Law",
    ]
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert "module 'exits_on_import_q' does not import (SystemExit: 0)" in err and not out.exists()
