"""The viewer: the recording in a real browser, the live server's lifetime, the failure path."""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import pinforce
from browser import find_chromium, screenshot, screenshots_around
from helpers import KINOVA, POSE_TURN, ROOT, UR5_POSE
from pinforce.cli.main import main
from pinforce.viewing.recording import write_recording
from pinforce.viewing.spec import SceneSpec

EXAMPLE = ROOT / "examples" / "circle_track.py"
OUTPUTS = ("summary.json", "trajectory.npz", "fig1_path.png", "fig2_control.png", "animation.html")
TIMEOUT_S = 120
Run = tuple[subprocess.CompletedProcess, Path]  # the finished process and its output folder


def example(*args: str) -> list[str]:
    return [sys.executable, str(EXAMPLE), *args]


@pytest.fixture(scope="module")
def taken_port() -> Iterator[int]:
    """A loopback port held open by the test, so the viewer cannot have it."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        yield sock.getsockname()[1]


@pytest.fixture(scope="module")
def port_taken_run(tmp_path_factory: pytest.TempPathFactory, taken_port: int) -> Run:
    """The paper's run, its viewer asked to serve on a port already taken."""
    out = tmp_path_factory.mktemp("port_taken")
    proc = subprocess.run(
        example("--out", str(out), "--viewer-port", str(taken_port)),
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    return proc, out


def test_port_taken_run_still_writes_results_and_exits_0(port_taken_run: Run) -> None:
    proc, out = port_taken_run
    assert proc.returncode == 0, proc.stderr
    for name in OUTPUTS:
        assert (out / name).is_file(), name
    said = [line for line in proc.stderr.splitlines() if "viewer" in line]
    assert len(said) == 1 and "viewer unavailable" in said[0] and "in use" in said[0], proc.stderr
    assert LIVE not in proc.stdout and ONCE not in proc.stdout


def test_run_folder_records_the_scene(port_taken_run: Run) -> None:
    """What the viewer needs is in the folder (tests/viewing/test_scene.py rebuilds scenes from it)."""
    summary = json.loads((port_taken_run[1] / "summary.json").read_text())
    assert Path(summary["urdf"]).is_absolute() and Path(summary["urdf"]).is_file()
    assert summary["end_effector"] == "tip" and summary["task_axes"] == "xz"
    assert summary["environment"] == "wall" and "wall" not in summary
    assert summary["environment_params"]["center"] == [0.0, 0.0]
    assert summary["environment_params"]["radius"] == 0.76
    spec = SceneSpec.from_metadata(pinforce.Result.load(port_taken_run[1]).metadata)
    assert spec.surface is not None
    np.testing.assert_allclose(np.linalg.norm(spec.surface.vertices, axis=1), 0.76, rtol=1e-12)


def test_view_writes_the_recording_of_the_run(port_taken_run: Run, tmp_path: Path) -> None:
    for name in ("summary.json", "trajectory.npz"):
        shutil.copy(port_taken_run[1] / name, tmp_path / name)
    assert main(["view", str(tmp_path), "--html"]) == 0
    assert (tmp_path / "animation.html").read_bytes() == (port_taken_run[1] / "animation.html").read_bytes()


def test_view_refuses_a_folder_that_is_not_a_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", str(tmp_path), "--html"]) == 2
    assert "not a run folder" in capsys.readouterr().err


def _rgb(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _blank(rgb: np.ndarray) -> bool:
    return bool(rgb.std() <= 10 or len(np.unique(rgb.reshape(-1, 3), axis=0)) <= 100)


def _shows_the_arm(png: bytes) -> dict[str, int]:
    """Pixels of each of planar3's link colours in a screenshot; empty if the screenshot is blank."""
    rgb = _rgb(png)
    if _blank(rgb):
        return {}
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    links = {  # orange 0.95 0.45 0.05, blue 0.10 0.35 0.85, green 0.15 0.70 0.25
        "orange": (r > 180) & (g > 60) & (g < 170) & (b < 90),
        "blue": (b > 150) & (b - r > 80) & (b - g > 40),
        "green": (g > 120) & (g - r > 50) & (g - b > 40),
    }
    return {colour: int(pixels.sum()) for colour, pixels in links.items()}


def _ready(png: bytes) -> bool:
    pixels = _shows_the_arm(png)
    return bool(pixels) and min(pixels.values()) > 150


def _assert_shows_the_arm(shot: Path) -> None:
    print(f"screenshot: {shot}")
    pixels = _shows_the_arm(shot.read_bytes())
    assert pixels, f"the screenshot {shot} is blank"
    for colour, count in pixels.items():
        assert count > 150, f"no {colour} link in {shot} ({count} pixels)"


@pytest.fixture
def chromium() -> str:
    """The browser of the rendering tests; they skip, saying so, where none is installed."""
    browser = find_chromium()
    if browser is None:
        pytest.skip("no Chromium found (apt-get install chromium); the recording was not rendered")
    return browser


def test_browser_renders_the_arm(port_taken_run: Run, chromium: str) -> None:
    """Headless Chromium opens animation.html from disk; the screenshot shows the arm's three colours."""
    page = port_taken_run[1] / "animation.html"
    shot = port_taken_run[1] / "screenshot.png"
    shot.write_bytes(screenshot(chromium, page.as_uri(), _ready, timeout_s=TIMEOUT_S - 30))
    _assert_shows_the_arm(shot)


HIDE_ARM = (
    'viewer.handle_command({type: "set_property", path: "/meshcat/arm", property: "visible", value: false})'
)


def _trail_box(png: bytes) -> tuple[float, float]:
    """The width and height of the red trail's bounding box in a screenshot, as fractions of the view's."""
    rgb = _rgb(png)
    red = (rgb[..., 0] > 150) & (rgb[..., 1] < 90) & (rgb[..., 2] < 90)  # the trail: 0.8 0.12 0.12
    rows, columns = np.nonzero(red)
    if not len(rows):
        return 0.0, 0.0
    height, width = red.shape
    return (np.ptp(columns) + 1) / width, (np.ptp(rows) + 1) / height


def _assert_frames_the_table_circle(png: bytes, shot: Path) -> None:
    """The whole circle drawn on the table (the trail at the run's end) spans at least an eighth of the
    view both ways: seen from above the table and near enough, not edge on (before issue 21 the UR5's
    spanned 0.28 x 0.11 of it, seen from the side)."""
    width, height = _trail_box(png)
    print(f"screenshot: {shot}; the table circle spans {width:.2f} x {height:.2f} of the view")
    assert width >= 0.125 and height >= 0.125, f"the table circle is edge on or small in {shot}"


def _recorded(scenario: Path, out: Path) -> str:
    """The run of ``scenario`` in ``out``, and its recording rewritten by `pinforce view --html`: its URI."""
    for args in (["run", str(scenario), "--no-viewer", "--out", str(out)], ["view", str(out), "--html"]):
        proc = subprocess.run(
            [sys.executable, "-m", "pinforce", *args], capture_output=True, text=True, timeout=TIMEOUT_S
        )
        assert proc.returncode == 0, proc.stderr
    return (out / "animation.html").as_uri()


def test_browser_renders_the_ur5s_meshes(tmp_path: Path, chromium: str) -> None:
    """The UR5 table run's recording, in headless Chromium: hiding the arm's meshes changes the picture,
    and the camera frames the circle on the table.

    Measured: 17 % of the pixels change by more than 20 levels; the circle spans 0.32 x 0.32 of the view.
    """
    page = _recorded(ROOT / "examples" / "scenarios" / "ur5_table.toml", tmp_path)
    shot = tmp_path / "ur5_table.png"
    changed = float(_changed_by(chromium, page, HIDE_ARM, shot).mean())
    print(f"screenshot: {shot}; hiding the arm changes {100 * changed:.1f} % of the pixels")
    assert changed > 0.03, f"the UR5's meshes do not show in {shot}"
    _assert_frames_the_table_circle(shot.read_bytes(), shot)


@pytest.mark.skipif(KINOVA is None, reason="example-robot-data's Kinova URDF is not installed")
def test_browser_frames_the_kinovas_table_circle(tmp_path: Path, chromium: str) -> None:
    """A second 3-D arm, outside the catalogue, its circle on a table along -y: framed from its task.

    Measured: the circle spans 0.16 x 0.17 of the view (the arm reaches 1 m, the circle is 0.2 m wide).
    """
    setup = pinforce.build(pinforce.load_scenario(ROOT / "examples" / "scenarios" / "kinova_table_pose.toml"))
    page = write_recording(pinforce.run_simulation(setup), tmp_path).as_uri()
    shot = tmp_path / "kinova_table_pose.png"
    png = screenshot(chromium, page, lambda png: not _blank(_rgb(png)), timeout_s=TIMEOUT_S - 30)
    shot.write_bytes(png)
    _assert_frames_the_table_circle(png, shot)


def test_browser_renders_a_pose_tasks_desired_frame(tmp_path: Path, chromium: str) -> None:
    """The UR5 pose task with its tool turning (POSE_TURN, 0.4 s): hiding the desired frame's translucent
    axes in the page changes the picture beside the tool.

    Measured: 432 pixels (of 800 x 600) change by more than 20 levels.
    """
    pytest.importorskip("example_robot_data")
    setup = pinforce.build(pinforce.load_scenario(UR5_POSE, overrides=POSE_TURN))
    page = write_recording(pinforce.run_simulation(setup), tmp_path).as_uri()
    hide = HIDE_ARM.replace("/meshcat/arm", "/meshcat/tool_desired")
    shot = tmp_path / "ur5_table_pose.png"
    changed = int(_changed_by(chromium, page, hide, shot).sum())
    print(f"screenshot: {shot}; hiding the desired frame changes {changed} pixels")
    assert changed > 100, f"the desired frame does not show in {shot}"


def _changed_by(chromium: str, page: str, hide: str, shot: Path) -> np.ndarray:
    """The pixels (height, width) that the script ``hide`` changes by more than 20 levels on ``page``;
    the screenshot before it is kept in ``shot`` and must not be blank."""
    before, after = screenshots_around(chromium, page, hide, lambda png: not _blank(_rgb(png)))
    shot.write_bytes(before)
    assert not _blank(_rgb(before)), f"the screenshot {shot} is blank"
    return np.abs(_rgb(before) - _rgb(after)).max(axis=2) > 20


def _get(url: str) -> bytes:
    with urllib.request.urlopen(url, timeout=5) as reply:
        return bytes(reply.read())


LIVE, ONCE = "viewer at ", "playing the run once at "  # a viewer that stays, and one that plays once


def _viewer_line(proc: subprocess.Popen[str]) -> str:
    """The line that gives the viewer's URL, read from the process's stdout."""
    assert proc.stdout is not None
    for line in proc.stdout:
        if line.startswith((LIVE, ONCE)):
            return line
    raise AssertionError(f"no viewer URL printed; stderr: {proc.stderr.read() if proc.stderr else ''}")


def _url_of(proc: subprocess.Popen[str]) -> str:
    return _viewer_line(proc).removeprefix(LIVE).removeprefix(ONCE).split()[0]


def _gone(url: str) -> bool:
    try:
        _get(url)
    except (urllib.error.URLError, ConnectionError):
        return True
    return False


def _descendants(pid: int) -> list[int]:
    """pid and every process below it, from /proc."""
    found, frontier = [pid], [pid]
    while frontier:
        parent = frontier.pop()
        for child in Path(f"/proc/{parent}/task/{parent}/children").read_text().split():
            found.append(int(child))
            frontier.append(int(child))
    return found


def _listening(pids: list[int]) -> list[tuple[str, int]]:
    """(address, port) of every TCP socket in LISTEN state that the processes hold, read from
    /proc/net/tcp and tcp6 (addresses as the kernel writes them, hex)."""
    inodes = set()
    for pid in pids:
        for fd in Path(f"/proc/{pid}/fd").iterdir():
            target = os.readlink(fd) if fd.is_symlink() else ""
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    sockets = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and inode in inodes:  # 0A: LISTEN
                address, port = local.split(":")
                sockets.append((address, int(port, 16)))
    return sockets


LOOPBACK = {"0100007F", "00000000000000000000000001000000"}  # 127.0.0.1 and ::1, as /proc/net shows them


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux's /proc")
def test_every_socket_the_viewer_listens_on_is_loopback(tmp_path: Path) -> None:
    proc = subprocess.Popen(
        example("--out", str(tmp_path), "--hold"), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        url = _url_of(proc)
        sockets = _listening(_descendants(proc.pid))
        ports = {port for _, port in sockets}
        assert int(url.rsplit(":", 1)[1].split("/")[0]) in ports  # the printed port is the one bound
        assert len(sockets) >= 2  # the web server and the ZMQ socket
        assert all(address in LOOPBACK for address, _ in sockets), sockets
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=TIMEOUT_S) == 130  # the run completed, then Ctrl-C stopped the viewer
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate()


@pytest.mark.parametrize("hold", [False, True], ids=["exits-when-shown", "hold-until-ctrl-c"])
def test_live_server_answers_on_loopback_then_is_gone(tmp_path: Path, hold: bool) -> None:
    """Without --hold and not at a terminal (`make demo | tee log`), the viewer plays the run once and
    closes: its URL is printed as such, never as a viewer that stays, and the log says how to keep it."""
    args = ["--out", str(tmp_path)] + (["--hold"] if hold else [])
    proc = subprocess.Popen(example(*args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = _viewer_line(proc)
        url = line.removeprefix(LIVE).removeprefix(ONCE).split()[0]
        assert url.startswith("http://127.0.0.1:")
        assert line.startswith(LIVE if hold else ONCE), line
        if not hold:
            assert "then the viewer closes" in line and "--hold keeps it serving until Ctrl-C" in line, line
        assert b"meshcat" in _get(url).lower()
        if hold:
            browser = find_chromium()
            if browser:  # the run replays until Ctrl-C: the live page, fed over its websocket, shows the arm
                shot = tmp_path / "live.png"
                shot.write_bytes(screenshot(browser, url, _ready, timeout_s=TIMEOUT_S - 30, settle=False))
                _assert_shows_the_arm(shot)
            proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=TIMEOUT_S) == (130 if hold else 0)  # Ctrl-C stopped the viewer: 130
    finally:
        if proc.poll() is None:
            proc.kill()
        rest, _ = proc.communicate()
    assert _gone(url), f"the viewer still answers at {url} after the script exited"
    assert (tmp_path / "animation.html").is_file()
    if not hold:
        (last,) = rest.splitlines()
        assert last.startswith("viewer closed after one playback") and "rerun with --hold" in last, last
        assert str(tmp_path / "animation.html") in last


def test_meshcat_missing_costs_one_line(
    port_taken_run: Run, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    result = pinforce.Result.load(port_taken_run[1])
    monkeypatch.setitem(sys.modules, "meshcat", None)  # import meshcat now raises ImportError
    assert pinforce.show(result, tmp_path) is None
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "meshcat is not installed" in err[0] and "pip install" in err[0]


def test_a_run_without_viewer_never_imports_meshcat(tmp_path: Path) -> None:
    code = (
        "import runpy, sys\n"
        f"sys.argv = [{str(EXAMPLE)!r}, '--no-viewer', '--out', {str(tmp_path)!r}]\n"
        "try:\n"
        f"    runpy.run_path({str(EXAMPLE)!r}, run_name='__main__')\n"
        "except SystemExit as exc:\n"
        "    assert exc.code == 0, exc.code\n"
        "assert 'meshcat' not in sys.modules, 'meshcat was imported'\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )
    assert proc.returncode == 0, proc.stderr
    assert not (tmp_path / "animation.html").exists()


def test_sigterm_during_playback_exits_143_and_kills_the_server(tmp_path: Path) -> None:
    proc = subprocess.Popen(
        example("--out", str(tmp_path), "--speed", "0.05"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = _url_of(proc)  # playing, at a twentieth of real time
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=TIMEOUT_S) == 143
    finally:
        if proc.poll() is None:
            proc.kill()
        _, err = proc.communicate()
    assert "Traceback" not in err and "SIGTERM" in err
    assert _gone(url)
    assert pinforce.Result.load(tmp_path).status == "completed"  # the run's files, whole


def _read_until(fd: int, text: str, timeout_s: float) -> str:
    """What a pseudo-terminal shows until ``text`` appears."""
    import select

    seen, deadline = "", time.monotonic() + timeout_s
    while text not in seen:
        ready, _, _ = select.select([fd], [], [], max(deadline - time.monotonic(), 0.0))
        if not ready:
            raise AssertionError(f"{text!r} never appeared; the terminal shows: {seen!r}")
        seen += os.read(fd, 4096).decode(errors="replace")
    return seen


def test_at_a_terminal_the_viewer_stays_up_plays_for_each_browser_and_on_enter(tmp_path: Path) -> None:
    """make demo at a terminal: the viewer waits for the user, instead of exiting before they can open it."""
    import pty

    master, slave = pty.openpty()
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.Popen(example("--out", str(tmp_path)), stdin=slave, stdout=slave, stderr=slave, env=env)
    os.close(slave)
    try:
        shown = _read_until(master, "Ctrl-C quits", TIMEOUT_S)
        url = shown.split("viewer at ", 1)[1].split()[0]
        assert b"meshcat" in _get(url).lower()  # still serving, after the run was written
        os.write(master, b"\n")
        _read_until(master, "playing", 30)
        browser = find_chromium()
        if browser:  # a browser that connects gets the run played for it
            screenshot(browser, url, _ready, timeout_s=60, settle=False)
            _read_until(master, "playing for the browser that connected", 30)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=TIMEOUT_S) == 130  # the run completed, then Ctrl-C stopped the viewer
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    assert _gone(url)
    assert (tmp_path / "animation.html").is_file()
