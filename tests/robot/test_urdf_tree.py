"""The URDF's tree, checked before Pinocchio sees it: a link with two parent joints, a loop of joints,
a diamond, or a floating or planar joint is refused in one line naming the link or joint, by every
command that builds a model (``inspect``, ``run`` and ``view``), never a crash.

The closed chain crashed Pinocchio's parser (a segmentation fault, status 139): those cases run in
their own processes, so that a regression fails the test rather than the test run.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER, PLANAR3
from pinforce.cli.main import main
from pinforce.robot.urdf import check_urdf_text

_LIMIT = '<axis xyz="0 -1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/>'


def _joint(name: str, parent: str, child: str, kind: str = "revolute") -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{_LIMIT}</joint>'
    )


def _planar3_with(*joints: str, links: str = "") -> str:
    """planar3 with more joints (and links) appended."""
    return PLANAR3.read_text().replace("</robot>", links + "".join(joints) + "</robot>")


CLOSED_CHAIN = _planar3_with(_joint("loop", "tip", "link1"))  # issue 21's case: rc 139 before
LINK = '<link name="{}"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>'
DIAMOND = _planar3_with(  # link1 -> a, link1 -> b, a -> c, b -> c: no loop, but c has two parents
    _joint("to_a", "link1", "a"),
    _joint("to_b", "link1", "b"),
    _joint("a_c", "a", "c"),
    _joint("b_c", "b", "c"),
    links="".join(LINK.format(n) for n in "abc"),
)
ISLAND = _planar3_with(  # a loop a -> b -> a beside the tree: Pinocchio dropped it silently
    _joint("a_b", "a", "b"), _joint("b_a", "b", "a"), links=LINK.format("a") + LINK.format("b")
)

CASES = {  # the URDF and what its one line says
    "closed chain": (CLOSED_CHAIN, "link 'link1' is the child of two joints, 'shoulder' and 'loop'"),
    "diamond": (DIAMOND, "link 'c' is the child of two joints, 'a_c' and 'b_c'"),
    "loop beside the tree": (ISLAND, "joints 'a_b', 'b_a' form a closed loop through links 'b', 'a'"),
    "joint to itself": (
        _planar3_with(_joint("self", "tip", "tip")),
        "joint 'self' joins link 'tip' to itself",
    ),
    "two links of one name": (_planar3_with(links=LINK.format("link2")), "two links are named 'link2'"),
    "two joints of one name": (
        _planar3_with(_joint("elbow", "tip", "a"), links=LINK.format("a")),
        "two joints are named 'elbow'",
    ),
    "floating joint": (
        _planar3_with(_joint("free", "tip", "a", "floating"), links=LINK.format("a")),
        "joint 'free' is floating; pinforce takes fixed-base arms",
    ),
    "planar joint": (
        _planar3_with(_joint("slide", "tip", "a", "planar"), links=LINK.format("a")),
        "joint 'slide' is planar; pinforce takes fixed-base arms",
    ),
    "unnamed robot": (PLANAR3.read_text().replace('<robot name="planar3">', "<robot>"), "has no name"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_urdf_that_is_not_one_tree_of_an_arm_is_refused_naming_the_link_or_joint(case: str) -> None:
    text, reason = CASES[case]
    with pytest.raises(pinforce.URDFError) as info:
        check_urdf_text(text, "arm.urdf")
    message = str(info.value)
    assert reason in message and "arm.urdf" in message and "\n" not in message, message


@pytest.mark.parametrize("case", ["diamond", "floating joint", "planar joint"])
def test_every_way_to_a_model_checks_the_tree(case: str, tmp_path: Path) -> None:
    """A file, its text (a sweep's task) and a catalogue-like source all go through the checks."""
    text, reason = CASES[case]
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    for build in (
        lambda: pinforce.Robot.from_urdf(path, "tip", "xz"),
        lambda: pinforce.Robot.from_urdf_text(text, "tip", "xz", "arm.urdf"),
        lambda: pinforce.Robot.from_urdf(path, "tip", "xz", locked_joints=[("wrist", 0.0)]),
    ):
        with pytest.raises(pinforce.URDFError, match=reason):
            build()


def _pinforce(*args: str | Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    command = [sys.executable, "-m", "pinforce", *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=120, env=env)


def _assert_refused(proc: subprocess.CompletedProcess[str], *fragments: str) -> None:
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, (proc.returncode, proc.stderr)  # -11 (or 139) was the crash
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def test_inspect_and_run_refuse_a_closed_chain_in_one_line(tmp_path: Path) -> None:
    urdf = tmp_path / "loop.urdf"
    urdf.write_text(CLOSED_CHAIN)
    reason = CASES["closed chain"][1]
    _assert_refused(_pinforce("inspect", urdf), reason, str(urdf))
    out = tmp_path / "out"
    run = _pinforce("run", PAPER, "--no-viewer", "--out", out, "--set", f"robot.urdf={urdf}")
    _assert_refused(run, reason)
    assert not out.exists()


def test_view_refuses_a_run_whose_urdf_became_a_closed_chain(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``pinforce view`` rebuilds the model from the URDF the run names: checked too."""
    urdf, out = tmp_path / "arm.urdf", tmp_path / "run"
    urdf.write_text(PLANAR3.read_text())
    argv = ["run", str(PAPER), "--no-viewer", "--out", str(out), "--set", f"robot.urdf={urdf}"]
    assert main([*argv, "--set", "simulation.duration=0.05"]) == 0, capsys.readouterr().err
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    urdf.write_text(CLOSED_CHAIN)
    _assert_refused(_pinforce("view", out, "--html"), CASES["closed chain"][1])
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before  # the run intact


@pytest.mark.parametrize("case", ["diamond", "loop beside the tree", "floating joint", "planar joint"])
def test_run_refuses_what_pinocchio_did_not_crash_on_in_one_line(
    case: str, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    """The diamond was exit 3 (LinAlgError); a floating or planar joint ran as a free body."""
    text, reason = CASES[case]
    urdf, out = tmp_path / "arm.urdf", tmp_path / "out"
    urdf.write_text(text)
    status = main(["run", str(PAPER), "--no-viewer", "--out", str(out), "--set", f"robot.urdf={urdf}"])
    lines = capfd.readouterr().err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and reason in lines[0] and str(urdf) in lines[0], lines
    assert not out.exists()
