"""Crafted run folders for `pinforce view` and `pinforce compare`: exit 2 and one line naming the file and
what is wrong, never exit 3, a crash or a load of whatever a header claims."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PAPER
from pinforce.cli.main import main

Craft = Callable[[Path], None]  # changes a copy of a good run folder


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The paper's first 0.05 s, its summary.json and trajectory.npz."""
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.05}))
    out = tmp_path_factory.mktemp("good")
    pinforce.run_simulation(setup).save(out)
    return out


def _arrays(run: Path) -> dict[str, np.ndarray]:
    with np.load(run / "trajectory.npz") as npz:
        return {name: npz[name] for name in npz.files}


def _change_array(name: str, change: Callable[[np.ndarray], np.ndarray]) -> Craft:
    def craft(run: Path) -> None:
        arrays = _arrays(run)
        arrays[name] = change(arrays[name])
        np.savez_compressed(run / "trajectory.npz", **arrays)

    return craft


def _change_summary(key: str, value: object) -> Craft:
    def craft(run: Path) -> None:
        summary = json.loads((run / "summary.json").read_text())
        summary[key] = value
        (run / "summary.json").write_text(json.dumps(summary))

    return craft


def _both(first: Craft, second: Craft) -> Craft:
    return lambda run: (first(run), second(run)) and None


def _deep_json(run: Path) -> None:
    (run / "summary.json").write_text("[" * 100_000 + "]" * 100_000)


def _huge_header(run: Path) -> None:
    """q's .npy header claims 10¹² × 3 float64 (24 TB) over a few bytes of data."""
    arrays = _arrays(run)
    with zipfile.ZipFile(run / "trajectory.npz", "w") as archive:
        for name, array in arrays.items():
            with archive.open(f"{name}.npy", "w") as member:
                if name == "q":
                    header = {"descr": "<f8", "fortran_order": False, "shape": (10**12, 3)}
                    np.lib.format.write_array_header_1_0(member, header)
                    member.write(array.tobytes())
                else:
                    np.lib.format.write_array(member, array)


CASES: dict[str, tuple[Craft, str]] = {  # how the folder is crafted, and what the one line says
    "q of the wrong width": (_change_array("q", lambda q: q[:, :2]), "q, v, U must have one width"),
    "F of the wrong width": (_change_array("F", lambda F: np.c_[F, F]), "must have one width"),
    "reversed t": (_change_array("t", lambda t: t[::-1].copy()), "t must increase"),
    "t going back once": (_change_array("t", lambda t: np.r_[t[:5], t[3], t[6:]]), "t must increase"),
    "NaN q": (_change_array("q", lambda q: np.where(np.arange(len(q))[:, None] == 7, np.nan, q)), "q is not"),
    "q of strings": (_change_array("q", lambda q: q.astype(str)), "not numbers"),
    "a 24 TB q": (_huge_header, "would take"),
    "deep JSON": (_deep_json, "nested too deeply"),
    "dt as a string": (_change_summary("dt_s", "fast"), "dt_s must be a finite number"),
}
VIEW_CASES: dict[str, tuple[Craft, str]] = {  # what only the viewer reads
    "unknown surface kind": (_change_summary("surface", {"kind": "torus", "radius": 1.0}), "unknown kind"),
    "surface of triangles on a 2-D task": (
        _change_summary("surface", {"vertices": [[0, 0], [1, 0], [0, 1]], "faces": [[0, 1, 2]]}),
        "segments",
    ),
    "surface face beyond its vertices": (
        _change_summary("surface", {"vertices": [[0, 0], [1, 0]], "faces": [[0, 5]]}),
        "outside its 2 vertices",
    ),
    "task axes of 3 letters": (
        _both(_change_summary("surface", None), _change_summary("task_axes", "xyz")),
        "X of 2 columns",
    ),
    "task axes not letters": (_change_summary("task_axes", "ab"), "not distinct letters"),
    "locked joint of a string": (_change_summary("robot_locked_joints", {"joint1": "up"}), "robot's model"),
}


def _crafted(good: Path, tmp_path: Path, craft: Craft) -> Path:
    run = tmp_path / "crafted"
    shutil.copytree(good, run)
    craft(run)
    return run


def _assert_one_line(status: int, err: str, *fragments: str) -> None:
    lines = err.strip().splitlines()
    assert status == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


@pytest.mark.parametrize("case", list(CASES))
def test_view_and_compare_refuse_a_crafted_folder(good: Path, tmp_path: Path, case: str, capsys) -> None:
    craft, says = CASES[case]
    run = _crafted(good, tmp_path, craft)
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    compare = ["compare", str(good), str(run), "--out", str(tmp_path / "c")]
    for argv in (["view", str(run), "--html"], compare):
        _assert_one_line(main(argv), capsys.readouterr().err, says, str(run))
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before  # nothing written into it
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize("case", list(VIEW_CASES))
def test_view_refuses_a_crafted_scene(good: Path, tmp_path: Path, case: str, capsys) -> None:
    craft, says = VIEW_CASES[case]
    run = _crafted(good, tmp_path, craft)
    _assert_one_line(main(["view", str(run), "--html"]), capsys.readouterr().err, says)
    assert not (run / "animation.html").exists()


def test_view_of_a_missing_end_effector_frame_is_one_line_not_a_segfault(good: Path, tmp_path: Path) -> None:
    """Pinocchio's getFrameId of a missing frame gives an id past the end; used, it crashed (rc 139)."""
    run = _crafted(good, tmp_path, _change_summary("end_effector", "no_such_frame"))
    argv = [sys.executable, "-m", "pinforce", "view", str(run), "--html"]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    _assert_one_line(proc.returncode, proc.stderr, "'no_such_frame'", "its frames are:", "tip", "link1")
    assert not (run / "animation.html").exists()


def test_the_good_folder_is_viewed_and_compared(good: Path, tmp_path: Path, capsys) -> None:
    """The crafted cases fail for what was crafted: the folder they were copied from passes."""
    run = _crafted(good, tmp_path, lambda run: None)
    assert main(["view", str(run), "--html"]) == 0
    assert main(["compare", str(good), str(run), "--out", str(tmp_path / "c")]) == 0
    assert (run / "animation.html").is_file() and (tmp_path / "c" / "compare.csv").is_file()


def test_a_run_of_a_billion_seconds_is_animated_in_at_most_max_frames(
    good: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A crafted t spanning 10⁹ s: the scene is not 6·10¹⁰ frames (60 per second) but MAX_FRAMES (51 here,
    6001 as shipped: 100 s at 60 per second)."""
    from pinforce.viewing import scene as scene_module
    from pinforce.viewing.recording import build_scene

    monkeypatch.setattr(scene_module, "MAX_FRAMES", 51)
    run = _crafted(good, tmp_path, _change_array("t", lambda t: np.linspace(0.0, 1e9, len(t))))
    scene = build_scene(pinforce.Result.load(run))
    assert len(scene.frames) == 51 and scene.fps == pytest.approx(50 / 1e9, rel=1e-12)


def test_arrays_too_large_together_are_refused(good: Path, tmp_path: Path, capsys, monkeypatch) -> None:
    """Each array within its bound, all of them beyond the total (a bound of 1 kB here, 4 GiB as shipped)."""
    from pinforce.simulation import saved

    monkeypatch.setattr(saved, "MAX_TOTAL_BYTES", 1000)
    run = _crafted(good, tmp_path, lambda run: None)
    _assert_one_line(main(["view", str(run), "--html"]), capsys.readouterr().err, "more than", "together")
