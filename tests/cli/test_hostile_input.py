"""Every case of the reliability issue, through the command line's entry point: the exit status,
one line on stderr naming what is wrong, no traceback, and earlier results left intact.

The cases run in this process (``pinforce.cli.main.main(argv)``, the function the ``pinforce``
command calls) so that forty of them cost seconds; tests/cli/test_main.py checks the same
contract through real processes.
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import pytest

from helpers import PAPER, PLANAR3, ROOT
from pinforce.cli.main import main

SWEEP_HEAD = f'scenario = "{PAPER.as_posix()}"\n'


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """The exit status and the stderr of one command."""
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        status = int(exc.code or 0)
    err = capsys.readouterr().err
    return status, err


def _assert_one_line(status: int, err: str, expected: int, *fragments: str) -> None:
    lines = err.strip().splitlines()
    assert status == expected, err
    assert len(lines) == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


SET_CASES = {  # --set KEY=VALUE: the key, the value and what the one line says
    "Kp as a string": ('controller.Kp="300"', "controller.Kp must be a number"),
    "Kp as strings": ('controller.Kp=["300", "500"]', "controller.Kp must be a number"),
    "Kp of 1e300": ("controller.Kp=1e300", "controller.Kp must be <= 1e+09"),
    "negative Ke": ("environment.Ke=-100", "environment.Ke must be >= 0"),
    "dKe below -Ke": ("environment.delta_Ke=-200", "Ke + delta_Ke must be a stiffness"),
    "C is nan": ("controller.C=nan", "controller.C must be a number"),
    "control period > run": ("simulation.control_period=10", "simulation.control_period must be <= 1"),
    "max joint speed nan": ("simulation.max_joint_speed=nan", "simulation.max_joint_speed must be a number"),
    "max joint speed 0": ("simulation.max_joint_speed=0", "simulation.max_joint_speed must be > 0"),
    "max joint speed -1": ("simulation.max_joint_speed=-1", "simulation.max_joint_speed must be > 0"),
    "torque limit nan": ("uncertainty.torque_limit=nan", "uncertainty.torque_limit must be a number"),
    "noise nan": ("uncertainty.noise_q=nan", "uncertainty.noise_q must be a number"),
    "dt 1e-300": ("simulation.dt=1e-300", "simulation.dt must be >= 1e-07"),
    "sweep inf": ("trajectory.sweep_deg=inf", "trajectory.sweep_deg must be a number"),
    "nullspace Kp nan": ("controller.nullspace.Kp=nan", "controller.nullspace.Kp must be a number"),
    "duration 1e6": ("simulation.duration=1e6", "simulation.duration must be <= 100000"),
    "memory budget": ("simulation.duration=1e5", "would record about"),
    "absolute name": ("name=/abs/path", "cannot name a run folder"),
    "dotted name": ("name=../../x", "cannot name a run folder"),
}


@pytest.mark.parametrize("case", list(SET_CASES))
def test_a_nonsense_value_is_one_line_and_status_2(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    setting, fragment = SET_CASES[case]
    out = tmp_path / "out"
    status, err = _run(["run", str(PAPER), "--no-viewer", "--out", str(out), "--set", setting], capsys)
    _assert_one_line(status, err, 2, fragment)
    assert not out.exists()  # refused before the run folder was made


def test_a_control_period_longer_than_the_run_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["run", str(PAPER), "--no-viewer", "--set", "simulation.duration=0.5"]
    status, err = _run([*argv, "--set", "simulation.control_period=1.0"], capsys)
    _assert_one_line(status, err, 2, "longer than the run")


def _urdf(tmp_path: Path, change: str) -> Path:
    text = PLANAR3.read_text()
    if change == "long chain":
        inertial = (
            '<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'
        )
        limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
        chain = "".join(
            f'<link name="c{i}">{inertial}</link><joint name="j{i}" type="revolute">'
            f'<parent link="{"base" if i == 0 else f"c{i - 1}"}"/><child link="c{i}"/>'
            f'<axis xyz="0 0 1"/>{limit}</joint>'
            for i in range(2000)
        )
        text = f'<robot name="chain"><link name="base"/>{chain}</robot>'
    else:
        pattern, replacement = {
            "negative mass": (r'<mass value="[0-9.]+"', '<mass value="-1.0"'),
            "nan mass": (r'<mass value="[0-9.]+"', '<mass value="nan"'),
            "zero mass with inertia": (r'<mass value="[0-9.]+"', '<mass value="0"'),
            "negative iyy": (r'iyy="[0-9.e-]+"', 'iyy="-0.1"'),
            "triangle inequality": (r'izz="[0-9.e-]+"', 'izz="10.0"'),
            "lower above upper": (r'lower="-[0-9.]+"', 'lower="5"'),
            "zero axis": (r'<axis xyz="[^"]+"', '<axis xyz="0 0 0"'),
            "mimic": (r"(</joint>)", r'<mimic joint="shoulder"/>\1'),
        }[change]
        text = re.sub(pattern, replacement, text, count=1)
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    return path


URDF_CASES = {
    "negative mass": "has mass -1.0 kg",
    "nan mass": "non-finite mass",
    "zero mass with inertia": "has mass 0.0 kg",
    "negative iyy": "not positive definite",
    "triangle inequality": "triangle inequality",
    "lower above upper": "lower limit 5.0 > upper limit",
    "zero axis": "axis",
    "mimic": "mimic",
    "long chain": "pinforce takes at most 200",
}


@pytest.mark.parametrize("case", list(URDF_CASES))
def test_an_arm_no_one_can_build_is_refused_naming_the_link_or_joint(
    case: str, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    urdf = _urdf(tmp_path, case)
    argv = ["run", str(PAPER), "--no-viewer", "--out", str(tmp_path / "o"), "--set", f"robot.urdf={urdf}"]
    status, err = _run(argv, capfd)  # captured at file-descriptor level: urdfdom's own printing shows
    _assert_one_line(status, err, 2, URDF_CASES[case])


def _digest(folder: Path) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir()) if p.is_file()
    }


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("finished") / "run"
    assert (
        main(["run", str(PAPER), "--no-viewer", "--out", str(out), "--set", "simulation.duration=0.2"]) == 0
    )
    return out


OUT_CASES = {
    "a file": (lambda tmp, run: tmp / "a-file", "is a file, not a folder"),
    "/dev/null": (lambda tmp, run: Path("/dev/null"), "is a file, not a folder"),
    "unwritable": (lambda tmp, run: Path("/proc/pinforce-out"), "cannot create the run folder"),
    "another run": (lambda tmp, run: run, "holds another run"),
}


@pytest.mark.parametrize("case", list(OUT_CASES))
def test_a_bad_out_costs_no_simulation_and_breaks_nothing(
    case: str, tmp_path: Path, finished_run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "a-file").write_text("not a folder")
    out = OUT_CASES[case][0](tmp_path, finished_run)
    before = _digest(finished_run)
    status, err = _run(["run", str(PAPER), "--no-viewer", "--out", str(out)], capsys)
    _assert_one_line(status, err, 2, OUT_CASES[case][1])
    assert "condition (10)" not in capsys.readouterr().out  # refused before the run was built
    assert _digest(finished_run) == before and (tmp_path / "a-file").read_text() == "not a folder"


def test_an_empty_out_and_a_port_out_of_range_are_usage_errors(capsys: pytest.CaptureFixture[str]) -> None:
    _assert_one_line(*_run(["run", str(PAPER), "--out", ""], capsys), 2, "the folder is empty")
    _assert_one_line(*_run(["run", str(PAPER), "--viewer-port", "99999"], capsys), 2, "out of range")


SPEC_CASES = {
    "parts not tables": ("part = [1, 2]\n", "part must be a list of tables"),
    "part named 5": ("[[part]]\nname = 5\n", "name and title must be strings"),
    "uniform of strings": (
        '[[part]]\n[part.random]\n"uncertainty.mass_scale" = {uniform = ["a", "b"]}\n',
        "needs two finite numbers",
    ),
    "uniform of a string": (
        '[[part]]\n[part.random]\n"uncertainty.mass_scale" = {uniform = [1, "b"]}\n',
        "needs two finite numbers",
    ),
    "negative std": (
        '[[part]]\n[part.random]\n"uncertainty.mass_scale" = {normal = [1, -1]}\n',
        "standard deviation >= 0",
    ),
    "report of an unswept key": (
        '[[part]]\n[part.grid]\n"controller.K" = [1, 2]\n[part.report]\nx = "controller.Kp"\n',
        "is not a swept key",
    ),
    "report of an unknown metric": (
        '[[part]]\n[part.grid]\n"controller.K" = [1, 2]\n[part.report]\nmetrics = ["speed"]\n',
        "unknown metric",
    ),
    "report of an unknown kind": (
        '[[part]]\n[part.grid]\n"controller.K" = [1, 2]\n[part.report]\nkind = "pie"\n',
        "kind must be one of lines, boundary",
    ),
    "a million runs": (
        '[[part]]\n[part.grid]\n"controller.K" = {start = 0, stop = 1, num = 1000000}\n',
        "the spec has 1000000 runs, more than max_runs = 100000",
    ),
    "a name that escapes": ('name = "../../../../x"\n[[part]]\n', "cannot name a run folder"),
}


@pytest.mark.parametrize("case", list(SPEC_CASES))
def test_a_bad_sweep_spec_is_refused_at_load(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    body, fragment = SPEC_CASES[case]
    spec = tmp_path / "spec.toml"
    spec.write_text(SWEEP_HEAD + body)
    status, err = _run(["sweep", str(spec), "--out", str(tmp_path / "s"), "--no-progress"], capsys)
    _assert_one_line(status, err, 2, fragment)
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize(
    ("address", "fragment"),
    [("notaurl", "is not a Dask scheduler address"), ("foo://x:1", "is not a Dask scheduler address")],
)
def test_a_malformed_scheduler_address_is_one_line(
    address: str, fragment: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = ROOT / "examples" / "sweeps" / "tiny.toml"
    status, err = _run(["sweep", str(spec), "--out", str(tmp_path), "--scheduler", address], capsys)
    _assert_one_line(status, err, 2, fragment)


DEEP = 5000  # far past Python's recursion limit, which tomllib and copy.deepcopy would hit
DEEP_CASES = {  # how a 5000-deep table is written: in the file, or by --set
    "inline arrays in the file": (f"x = {'[' * DEEP}{']' * DEEP}\n", []),
    "inline tables in the file": (f"x = {'{a=' * DEEP}1{'}' * DEEP}\n", []),
    "dotted keys in the file": (f"{'.'.join(['a'] * DEEP)} = 1\n", []),
    "an array by --set": ("", ["--set", f"controller.Kp={'[' * DEEP}{']' * DEEP}"]),
    "a dotted key by --set": ("", ["--set", f"{'.'.join(['a'] * DEEP)}=1"]),
}


@pytest.mark.parametrize("case", list(DEEP_CASES))
def test_a_5000_deep_toml_is_one_line_and_status_2(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    extra, sets = DEEP_CASES[case]
    scenario = tmp_path / "deep.toml"
    scenario.write_text(extra + PAPER.read_text(encoding="utf-8"), encoding="utf-8")
    scenario.with_name("planar3.urdf").write_text(PLANAR3.read_text(encoding="utf-8"), encoding="utf-8")
    argv = ["run", str(scenario), "--no-viewer", "--out", str(tmp_path / "o"), *sets]
    _assert_one_line(*_run([*argv, "--set", "robot.urdf=planar3.urdf"], capsys), 2, "more than 32 deep")
    assert not (tmp_path / "o").exists()


def test_a_5000_deep_sweep_spec_is_one_line_and_status_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = tmp_path / "spec.toml"
    spec.write_text(SWEEP_HEAD + f"[[part]]\nx = {'[' * DEEP}{']' * DEEP}\n")
    status, err = _run(["sweep", str(spec), "--out", str(tmp_path / "s"), "--no-progress"], capsys)
    _assert_one_line(status, err, 2, "more than 32 deep")


@pytest.mark.parametrize("speed", ["1e-300", "0", "-1", "nan", "inf", "-inf", "1e300", "fast"])
@pytest.mark.parametrize("command", ["run", "view"])
def test_a_playback_speed_out_of_range_is_refused_before_any_work(
    command: str, speed: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    argv = ["run", str(PAPER), "--out", str(out)] if command == "run" else ["view", str(tmp_path)]
    status, err = _run([*argv, f"--speed={speed}"], capsys)
    _assert_one_line(status, err, 2, f"speed '{speed}'", "give 0.01 to 100")
    assert not out.exists()
