"""Keys of another type, through the command line (``main(argv)``, in this process): a key that the
chosen type does not read but another type of its kind declares (a built-in, or a plug-in type the
file names) is one warning line naming it and the types that read it, and is listed under
``ignored`` in summary.json; a key that no type of the kind declares is refused, status 2."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER, ROOT
from pinforce.cli.main import main
from pinforce.scenario.typed import IgnoredKeyWarning

BALL = ROOT / "examples" / "plugins" / "joint_pd_on_ball.toml"
SHORT = ("--set", "simulation.duration=0.05", "--allow-unstable")  # no preflight: the keys are the point


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, list[str], dict | None]:
    """The status, the lines on stderr and the summary of ``pinforce run ARGV --out OUT``."""
    status = main(["run", "--no-viewer", *SHORT, *argv])
    out = Path(argv[argv.index("--out") + 1])
    summary = (out / "summary.json").read_text(encoding="utf-8") if (out / "summary.json").exists() else None
    return status, capsys.readouterr().err.strip().splitlines(), json.loads(summary) if summary else None


def _warnings(lines: list[str]) -> list[str]:
    return [line for line in lines if "ignored, as the chosen types do not read them" in line]


@pytest.fixture(scope="module")
def ball(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """examples/plugins (its scenario and its two plug-in files) in a folder of its own."""
    folder = tmp_path_factory.mktemp("plugins") / "plugins"
    shutil.copytree(BALL.parent, folder)
    text = (folder / BALL.name).read_text(encoding="utf-8")
    urdf = (ROOT / "robots" / "planar3" / "planar3.urdf").as_posix()
    (folder / BALL.name).write_text(text.replace("../../robots/planar3/planar3.urdf", urdf), encoding="utf-8")
    return folder / BALL.name


CASES = {  # the --set flags on a scenario, and the ignored keys with the types that read them
    "a force setpoint on law (8)": (
        PAPER,
        ["controller.force_setpoint=50"],
        {"controller.force_setpoint": ["force-position"]},
    ),
    "law (8)'s keys under impedance": (
        PAPER,
        ["controller.type=impedance"],
        {
            "controller.Lambda": ["robust", "sliding-mode"],
            "controller.K": ["robust"],
            "controller.C": ["robust"],
        },
    ),
    "the wall's keys in free space": (
        PAPER,
        ["environment.type=none"],
        {f"environment.{k}": None for k in ("Ke", "delta_Ke", "depth", "damping", "friction")}
        | {"environment.slip_velocity": None},
    ),
    "the chosen type's own key": (PAPER, ["trajectory.sweep_deg=90"], {}),
    "the file's plug-in law's keys under impedance": (
        "ball",
        ["controller.type=impedance", "controller.Kp=300", "controller.Kv=30"],
        {f"controller.{k}": ["joint_pd:JointPD"] for k in ("Kp_joint", "Kv_joint")},
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_key_the_chosen_type_does_not_read_is_one_warning_and_listed_as_ignored(
    case: str, ball: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario, sets, expected = CASES[case]
    path = ball if scenario == "ball" else scenario
    argv = [str(path), "--out", str(tmp_path / "out"), *(f"--set={s}" for s in sets)]
    status, lines, summary = _run(argv, capsys)
    assert status == 0 and summary is not None, lines
    assert set(summary["ignored"]) == set(expected)
    for key, readers in expected.items():
        assert readers is None or summary["ignored"][key] == readers, summary["ignored"]
    warned = _warnings(lines)
    assert len(warned) == (1 if expected else 0) and "Traceback" not in "\n".join(lines), lines
    for key, readers in summary["ignored"].items():
        assert f"{key} (read by {', '.join(map(repr, readers))}, not by " in warned[0]


def test_a_key_in_the_file_that_the_chosen_type_does_not_read_is_warned_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Not only --set: a scenario file whose [controller] holds another type's key."""
    text = PAPER.read_text(encoding="utf-8").replace("C = [1.0, 1.0]", "C = [1.0, 1.0]\nforce_setpoint = 5.0")
    scenario = tmp_path / "paper.toml"
    scenario.write_text(text.replace("../../robots", (ROOT / "robots").as_posix()), encoding="utf-8")
    status, lines, summary = _run([str(scenario), "--out", str(tmp_path / "out")], capsys)
    assert (
        status == 0
        and summary is not None
        and summary["ignored"] == {"controller.force_setpoint": ["force-position"]}
    )
    assert len(_warnings(lines)) == 1


REFUSED = {  # a key that no type of the kind declares: status 2, one line, no folder
    "a plug-in's key, its law not in the file": (PAPER, "controller.omega_n=3", "controller.omega_n"),
    "nothing's key on the file's plug-in": ("ball", "controller.omega_n=3", "controller.omega_n"),
    "nothing's key on an environment": (PAPER, "environment.stiffness=3", "environment.stiffness"),
    "nothing's key on a trajectory": (PAPER, "trajectory.speed=3", "trajectory.speed"),
}


@pytest.mark.parametrize("case", list(REFUSED))
def test_a_key_no_type_of_its_kind_declares_is_refused(
    case: str, ball: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario, setting, key = REFUSED[case]
    out = tmp_path / "out"
    path = ball if scenario == "ball" else scenario
    status, lines, _ = _run([str(path), "--out", str(out), f"--set={setting}"], capsys)
    assert status == 2 and len(lines) == 1 and f"unknown key '{key}'" in lines[0], lines
    assert not out.exists()


def test_a_run_of_a_loaded_file_warns_once_and_a_parsed_table_only_lists(ball: Path) -> None:
    """The library: building a run of load_scenario's scenario is one IgnoredKeyWarning; parse_scenario
    (a sweep's runs) lists, silently, and knows the file's plug-in types only if given the table as
    written."""
    overrides = {"controller.type": "impedance", "controller.Kp": 300.0, "controller.Kv": 30.0}
    scenario = pinforce.load_scenario(ball, overrides={**overrides, "simulation.duration": 0.05})
    assert set(scenario.ignored) == {"controller.Kp_joint", "controller.Kv_joint"}
    with pytest.warns(IgnoredKeyWarning) as caught:
        pinforce.build(scenario, allow_unstable=True)
    assert len(caught) == 1 and "controller.Kp_joint (read by 'joint_pd:JointPD', not by 'impedance')" in str(
        caught[0].message
    )
    written = pinforce.scenario.toml.read_toml(ball, "scenario", pinforce.ScenarioError)
    table = json.loads(json.dumps(written))
    for key, value in overrides.items():
        pinforce.scenario.toml.set_dotted(table, key, value)
    parsed = pinforce.scenario.load.parse_scenario(table, ball, written=written)
    assert parsed.ignored == scenario.ignored and not parsed.warn_ignored
    with pytest.raises(pinforce.ScenarioError, match=r"unknown key 'controller\.Kp_joint'"):
        pinforce.scenario.load.parse_scenario(table, ball)


def test_a_refused_run_says_one_line_not_the_warning_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An ignored key and a refusal (condition (10) broken): the refusal alone, status 2."""
    out = tmp_path / "out"
    argv = [str(PAPER), "--out", str(out), "--set=controller.force_setpoint=5", "--set=controller.Kp=10"]
    status = main(["run", "--no-viewer", *SHORT[:2], *argv])
    lines = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and "condition (10) is broken" in lines[0], lines
