"""Gains of law (8) as a validated value object, and condition (10)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PAPER, PAPER_CONDITION_10, UR5_POSE
from pinforce.cli.main import main


def test_paper_gains_satisfy_condition_10(paper_gains: pinforce.RobustGains) -> None:
    c = pinforce.condition_10(paper_gains.Kp, paper_gains.Kv, np.diag([100.0, 100.0]), np.diag([20.0, 50.0]))
    assert c.holds
    assert c.margin == pytest.approx(180.0)  # min(300 − 120, 500 − 150)
    np.testing.assert_allclose(c.eigenvalues, [180.0, 350.0])
    assert "(margin 180 N/m), smallest eigenvalue of Kv = 200 N·s/m" in c.detail
    assert (c.key, c.title, c.hint) == ("condition_10", "condition (10)", "raise Kp")
    assert c.summary() == PAPER_CONDITION_10


POSE_KE = (np.diag([1000.0, 1000.0, 1000.0]), np.diag([200.0, 200.0, 500.0]))  # ur5_table_pose's table


def _pose_gains(kp_rot: float, kv_rot: float) -> tuple[np.ndarray, np.ndarray]:
    kp = np.diag([6000.0, 6000.0, 2500.0, kp_rot, kp_rot, kp_rot])
    return kp, np.diag([600.0, 600.0, 1200.0, kv_rot, kv_rot, kv_rot])


def test_condition_10_on_a_pose_task_is_reported_by_block_each_in_its_unit() -> None:
    """The rotation block's 5 N·m/rad is no margin in N/m: the position block's is 1000 N/m."""
    c = pinforce.condition_10(*_pose_gains(5.0, 2.0), *POSE_KE)
    assert c.holds and c.margin == 1000.0  # the contract: K1's position block, in N/m
    assert "[1000, 4800, 4800] on the position rows (margin 1000 N/m)" in c.detail
    assert "[5, 5, 5] on the rotation rows (margin 5 N·m/rad)" in c.detail
    assert "Kv = 600 N·s/m on the position rows, 2 N·m·s/rad on the rotation rows" in c.detail
    assert "margin 5 N/m" not in c.detail and "coupled" not in c.detail
    summary = c.summary()
    assert (summary["margin"], summary["margin_rot"], summary["kv_min"], summary["kv_rot_min"]) == (
        1000.0,
        5.0,
        600.0,
        2.0,
    )
    assert summary["eigenvalues"] == [5.0, 5.0, 5.0, 1000.0, 4800.0, 4800.0]  # the whole K1's


def test_a_broken_rotation_block_breaks_condition_10_and_says_to_raise_kp_rot() -> None:
    c = pinforce.condition_10(*_pose_gains(0.0, 2.0), *POSE_KE)
    assert not c.holds and c.margin == 1000.0 and c.summary()["margin_rot"] == 0.0
    assert c.hint == "raise Kp_rot"


def test_a_coupled_pose_gain_is_judged_as_a_whole() -> None:
    """Blocks each positive definite, the whole not: (10) is broken, and the line says why."""
    kp, kv = _pose_gains(100.0, 2.0)
    kp[0, 3] = kp[3, 0] = 800.0  # x against the rotation about x: det [[4800, 800], [800, 100]] < 0
    c = pinforce.condition_10(kp, kv, *POSE_KE)
    assert not c.holds and c.margin == 1000.0 and c.summary()["margin_rot"] == 100.0
    assert "for the whole, coupled matrix" in c.detail and c.eigenvalues[0] < 0.0


@pytest.mark.parametrize(
    ("path", "sets", "line", "fields"),
    [
        (
            PAPER,
            [],
            "eigenvalues of Kp - Ke - dKe = [180, 350] (margin 180 N/m), "
            "smallest eigenvalue of Kv = 200 N·s/m",
            {"margin": 180.0, "margin_rot": None, "kv_min": 200.0, "kv_rot_min": None},
        ),
        (
            UR5_POSE,
            ["--set", "controller.Kp_rot=5.0", "--set", "controller.Kv_rot=2.0"],
            "eigenvalues of Kp - Ke - dKe = [1000, 4800, 4800] on the position rows (margin 1000 N/m), "
            "[5, 5, 5] on the rotation rows (margin 5 N·m/rad), smallest eigenvalue of Kv = 600 N·s/m on "
            "the position rows, 2 N·m·s/rad on the rotation rows",
            {"margin": 1000.0, "margin_rot": 5.0, "kv_min": 600.0, "kv_rot_min": 2.0},
        ),
    ],
    ids=["paper", "ur5-pose"],
)
def test_a_runs_printed_line_and_summary_give_condition_10_by_block(
    path: Path,
    sets: list[str],
    line: str,
    fields: dict[str, float | None],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    out = tmp_path / "run"
    argv = ["run", str(path), "--no-viewer", "--out", str(out), "--set", "simulation.duration=0.01", *sets]
    assert main(argv) == 0
    printed = capsys.readouterr().out.splitlines()[0]
    assert printed == f"condition (10) holds: {line}"
    found = json.loads((out / "summary.json").read_text())["condition_10"]
    assert found["holds"] is True and {key: found[key] for key in fields} == fields


def test_condition_10_needs_kv_positive_definite(paper_gains: pinforce.RobustGains) -> None:
    c = pinforce.condition_10(
        paper_gains.Kp, np.diag([200.0, -1.0]), np.diag([100.0, 100.0]), np.zeros((2, 2))
    )
    assert not c.holds and c.margin == pytest.approx(200.0)  # K1 > 0, but Kv is not
    assert "smallest eigenvalue of Kv = -1" in c.detail


def test_condition_10_breaks_when_stiffness_uncertainty_exceeds_kp(paper_gains: pinforce.RobustGains) -> None:
    c = pinforce.condition_10(paper_gains.Kp, paper_gains.Kv, np.diag([100.0, 100.0]), np.diag([250.0, 50.0]))
    assert not c.holds and c.margin == pytest.approx(-50.0)
    assert "is broken" in c.describe() and "-50" in c.describe()
    np.testing.assert_allclose(c.eigenvalues, [-50.0, 350.0])


def test_per_axis_scalar_and_matrix_forms_agree() -> None:
    a = pinforce.RobustGains.from_values(2, [300, 500], [200, 350], 10, 30, [1, 1])
    b = pinforce.RobustGains.from_values(2, [[300, 0], [0, 500]], np.diag([200, 350]), [10, 10], 30, 1)
    for name in ("Kp", "Kv", "Lambda", "C"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


@pytest.mark.parametrize(
    "changes, pattern",
    [
        (dict(Kp=[1.0, 2.0, 3.0]), r"gain Kp has shape \(3,\); expected 2 diagonal entries"),
        (dict(Kv=[[1.0, 2.0, 3.0]]), r"gain Kv has shape \(1, 3\)"),
        (dict(C=[1.0, 1.0, 1.0]), r"gain C has shape \(3,\); expected \(2,\)"),
        (dict(K=[1.0, 2.0]), "gain K must be a scalar"),
        (dict(Kv=[200.0, -1.0]), "Kv must be positive definite"),
        (dict(Lambda=[0.0, 1.0]), "Lambda must be positive definite"),
        (dict(K=-1.0), "K must be a finite scalar >= 0"),
        (dict(Kp=[[300.0, 1.0], [0.0, 500.0]]), "Kp must be symmetric"),
    ],
)
def test_bad_gains_name_the_gain(changes: dict, pattern: str) -> None:
    values = dict(Kp=[300, 500], Kv=[200, 350], Lambda=[10, 10], K=30, C=[1, 1])
    values.update(changes)
    with pytest.raises(pinforce.InvalidGain, match=pattern):
        pinforce.RobustGains.from_values(2, **values)


@pytest.mark.parametrize(
    ("sets", "words"),
    [
        ([], "gain inertia is for the 3 position rows; give inertia_rot for the 3 rotation rows too"),
        (["--set", "controller.Kp_rot=[]"], "gain Kp is for the 3 position rows; give Kp_rot for the 3"),
        (["--set", "controller.Kv_rot=[]"], "gain Kv is for the 3 position rows; give Kv_rot for the 3"),
    ],
    ids=["inertia", "stiffness", "damping"],
)
def test_impedances_missing_rotation_block_names_the_key_to_give(
    sets: list[str], words: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """docs/pose.md: the impedance's Md, Kd, Dd are the keys inertia, Kp, Kv (not "Md_rot")."""
    out = tmp_path / "run"
    argv = ["run", str(UR5_POSE), "--no-viewer", "--out", str(out), "--set", "controller.type=impedance"]
    assert main([*argv, "--set", "controller.inertia_rot=0.05", *sets] if sets else argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err and words in err, err
    assert "Md" not in err and "Kd" not in err and "Dd" not in err and not out.exists()
