"""The FR3 table circle (examples/scenarios/fr3_table.toml) run by ``pinforce run --robot`` through
libfranka against franky-sim, whose MuJoCo scene has a table: it tracks and presses, read from MuJoCo's
contact in the server; and each limit tripped on purpose ends in an orderly stop, exit status 4, a whole
run folder and a robot left idle. Times are the robot's (tick-based) clock, never the wall's."""

from __future__ import annotations

import json
import shutil
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pinforce.cli.main import main

SCENARIO = Path(__file__).parents[3] / "examples" / "scenarios" / "fr3_table.toml"
# The table's top [m]: the flange touches it about 2 mm above the reference, which lies 6 mm below the
# scenario's surface (z = 0.25 m): Kp_z = 2500 N/m then presses about 5 N; the hand and fingers
# reach 0.112 m below the flange (franky-sim's MJCF).
TABLE_TOP = 0.1347
DEADLINE = 4e-3  # [s]: the law here is not compiled, and the machine may be loaded (the 5 ms law trips)


LAWS = '''
import os
import signal
import time

import numpy as np

from pinforce.control.robust import RobustTrackingController
from pinforce.signals import started


def drawing(ref):
    """Whether the reference has left the circle's start, x = 0.58 m, by 5 mm (t > 0.43 s)."""
    return ref.Xd[0] < 0.575


class NaNLaw(RobustTrackingController):
    """Law (8) until the circle is under way, then NaN."""

    def compute(self, state, ref):
        out = super().compute(state, ref)
        return out._replace(U=out.U * np.nan) if drawing(ref) else out


class SlowLaw(RobustTrackingController):
    """Law (8) that takes 5 ms a cycle once the circle is under way."""

    def compute(self, state, ref):
        if drawing(ref):
            time.sleep(5e-3)
        return super().compute(state, ref)


class Signalled(RobustTrackingController):
    """Law (8) that, once the circle is under way, sends its own process the signal $SIGNAL once
    (the user's Ctrl-C or SIGTERM, at a known robot time); not in the build's step-size preflight."""

    sent = False

    def compute(self, state, ref):
        if drawing(ref) and started() and not self.sent:
            self.sent = True
            os.kill(os.getpid(), getattr(signal, os.environ["SIGNAL"]))
        return super().compute(state, ref)
'''


def beside_laws(tmp_path: Path) -> Path:
    """The scenario copied beside the file of the plug-in laws above."""
    scenario = tmp_path / SCENARIO.name
    shutil.copy(SCENARIO, scenario)
    (tmp_path / "laws.py").write_text(textwrap.dedent(LAWS))
    return scenario


def start_posture() -> list[float]:
    """The scenario's q0 (the IK of Xd(0)), as the run builds it."""
    from pinforce.scenario.build import build
    from pinforce.scenario.load import load_scenario

    return [float(x) for x in build(load_scenario(SCENARIO)).q0]


def lowered_torque_limit() -> str:
    """plant.torque_limit 2 N·m above |G(q0)|: the law's press (15 N into the air, no table here) and
    the circle need more."""
    from pinforce.scenario.build import build
    from pinforce.scenario.load import load_scenario

    setup = build(load_scenario(SCENARIO))
    return f"plant.torque_limit={(np.abs(setup.robot.gravity(setup.q0)) + 2.0).tolist()}"


def run(host: str, out: Path, *sets: str, scenario: Path = SCENARIO) -> int:
    """``pinforce run SCENARIO --robot HOST`` against franky-sim; its exit status."""
    keys = ["plant.realtime=false", "plant.force_source=franky_sim", f"plant.deadline={DEADLINE}"]
    flags = [f for key in [*keys, *sets] for f in ("--set", key)]
    return main(["run", str(scenario), "--robot", host, "--no-viewer", "--out", str(out), *flags])


def summary(out: Path) -> dict[str, Any]:
    return dict(json.loads((out / "summary.json").read_text()))


def mode_of(host: str) -> str:
    import pylibfranka

    from pinforce.plants.franka.connection import mode_name

    return mode_name(pylibfranka.Robot(host, pylibfranka.RealtimeConfig.kIgnore).read_once())


def test_the_fr3_table_circle_tracks_and_presses_about_5_n(franky_sim: Any, tmp_path: Path) -> None:
    sim = franky_sim(q0=start_posture(), table_top=TABLE_TOP, contact_log=tmp_path / "contacts.npy")
    out = tmp_path / "run"
    status = run(sim.host, out)
    s = summary(out)
    assert status == 0, s.get("supervisor_trip")
    assert s["plant"] == "franka" and s["supervisor_trip"] is None and s["robot_mode_after"] == "Idle"
    assert s["backend"] == "python"  # the law on the robot; never pinforce's compiled plant
    assert mode_of(sim.host) == "Idle"
    timing = s["timing"]
    assert timing["cycles"] == s["steps"] == 3500 and timing["command_success_rate"]["min"] > 0.9
    assert {"p50", "p99", "max"} <= timing["compute_time_s"].keys() and timing["deadline_misses"] >= 0
    d = np.load(out / "trajectory.npz")
    in_plane = np.linalg.norm((d["Xd"] - d["X"])[:, :2], axis=1)
    # within a few mm of the circle, while pressing (measured: rms 3.3 mm, max 5.4 mm)
    assert in_plane.max() < 8e-3 and np.sqrt(np.mean(in_plane**2)) < 5e-3
    log = sim.contacts()  # (connection, robot time [s], normal force [N])
    ours = log[np.argmax(log[:, 1]), 0]  # the run's: the longest (the others only read a state)
    t0 = s["robot_time_at_start_s"]
    run_rows = log[(log[:, 0] == ours) & (log[:, 1] > t0) & (log[:, 1] <= t0 + 3.5)]
    assert len(run_rows) >= 3500
    press = run_rows[:, 2]
    print(
        f"fr3_table over libfranka: in-plane error rms {1e3 * np.sqrt(np.mean(in_plane**2)):.2f} mm, max "
        f"{1e3 * in_plane.max():.2f} mm; MuJoCo's press mean {press.mean():.2f} N, median "
        f"{np.median(press):.2f} N, last 0.5 s {press[-500:].mean():.2f} N, out of contact "
        f"{100 * np.mean(press < 0.01):.0f} % of cycles; pinforce's estimate |F| mean "
        f"{np.linalg.norm(d['F'], axis=1).mean():.2f} N; compute p50 / p99 / max "
        f"{1e3 * timing['compute_time_s']['p50']:.3f} / {1e3 * timing['compute_time_s']['p99']:.3f} / "
        f"{1e3 * timing['compute_time_s']['max']:.3f} ms; cycle period p50 / p99 "
        f"{1e3 * timing['cycle_period_s']['p50']:.3f} / {1e3 * timing['cycle_period_s']['p99']:.3f} ms"
    )
    assert 3.0 < run_rows[:, 2].mean() < 7.0  # MuJoCo's own contact force: about 5 N
    estimate = np.linalg.norm(d["F"], axis=1)  # pinforce's, from the measured joint torques
    assert s["contact_force_source"].startswith("pinforce's momentum observer")
    assert abs(estimate.mean() - run_rows[:, 2].mean()) < 1.5  # measured: 6.6 N against 6.0 N


def test_a_dry_run_records_the_law_but_holds_the_arm(franky_sim: Any, tmp_path: Path) -> None:
    q0 = start_posture()
    sim = franky_sim(q0=q0)  # no table: the law would move the arm down 6 mm into the air
    out = tmp_path / "run"
    limit = lowered_torque_limit()  # the law would break it; the hold does not
    assert run(sim.host, out, "plant.shadow=true", "simulation.duration=0.5", limit) == 0
    s = summary(out)
    assert s["shadow"] is True and s["supervisor_trip"] is None and mode_of(sim.host) == "Idle"
    assert s["shadow_law_trip"]["limit"] == "torque_limit"  # what the law would have done, recorded
    d = np.load(out / "trajectory.npz")
    assert np.abs(d["q"] - np.array(q0)).max() < 5e-3  # held where it started
    assert np.abs(d["U"]).max() > 1.0  # the law's commands were computed and recorded


TRIPS: dict[str, tuple[list[Any], str | None, float]] = {  # limit: (keys or makers of one, the law
    # file's class or None, earliest robot time of the trip [s]); contact_force_limit with the table
    "workspace": (["plant.workspace_min=[0.55, -0.9, 0.0]"], None, 0.1),  # the circle starts at x = 0.58
    "non_finite": ([], "NaNLaw", 0.4),
    "deadline": ([], "SlowLaw", 0.4),
    "torque_limit": ([lowered_torque_limit], None, 0.0),
    "contact_force_limit": (["plant.contact_force_limit=2.0"], None, 0.0),  # about 5 N on the table
}


@pytest.mark.parametrize("limit", TRIPS)
def test_each_limit_trips_into_an_orderly_stop_with_a_whole_run_folder(
    franky_sim: Any, tmp_path: Path, limit: str
) -> None:
    made, law, earliest = TRIPS[limit]
    keys = [k() if callable(k) else k for k in made]
    scenario = SCENARIO
    if law is not None:
        scenario = beside_laws(tmp_path)
        keys = [*keys, f'controller.type="laws:{law}"']
    sim = franky_sim(q0=start_posture(), table_top=TABLE_TOP if limit == "contact_force_limit" else None)
    out = tmp_path / "run"
    assert run(sim.host, out, *keys, scenario=scenario) == 4
    s = summary(out)
    assert s["supervisor_trip"]["limit"] == limit
    assert s["orderly_stop"]["cycles"] >= 1 and s["robot_mode_after"] == "Idle"
    assert mode_of(sim.host) == "Idle"
    d = np.load(out / "trajectory.npz")  # the run up to the trip, whole
    assert len(d["t"]) == s["steps"] + 1 and earliest <= d["t"][-1] < 3.5


@pytest.mark.parametrize(("name", "status"), [("SIGTERM", 143), ("SIGINT", 130)])
def test_a_signal_ends_in_the_orderly_stop_with_the_run_written(
    franky_sim: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, status: int
) -> None:
    monkeypatch.setenv("SIGNAL", name)
    sim = franky_sim(q0=start_posture())
    out = tmp_path / "run"
    assert run(sim.host, out, 'controller.type="laws:Signalled"', scenario=beside_laws(tmp_path)) == status
    s = summary(out)
    assert s["supervisor_trip"] is None and s["orderly_stop"]["cycles"] >= 1
    assert s["robot_mode_after"] == "Idle" and mode_of(sim.host) == "Idle"
    assert 0.4 <= np.load(out / "trajectory.npz")["t"][-1] < 3.5


def test_bad_input_is_one_line_and_status_2_before_any_torque(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("pylibfranka")
    ur5 = SCENARIO.with_name("ur5_table.toml")
    cases: dict[str, tuple[Path, list[str], str]] = {  # what is wrong: (scenario, keys, the words)
        "unreachable": (SCENARIO, [], "cannot reach a Franka at 127.0.0.254:1337"),
        "not the robot": (ur5, [], "a Franka arm has 7 joints; the scenario's robot has 6"),
    }
    compiled = ["--backend", "compiled", "--no-viewer", "--out", str(tmp_path / "run")]
    assert main(["run", str(SCENARIO), "--robot", "127.0.0.254", *compiled]) == 2
    assert "the compiled backend integrates pinforce's own plant" in capsys.readouterr().err
    for scenario, keys, words in cases.values():
        assert run("127.0.0.254", tmp_path / "run", *keys, scenario=scenario) == 2
        err = capsys.readouterr().err.strip()
        assert words in err and len(err.splitlines()) == 1
        assert not (tmp_path / "run" / "summary.json").exists()


def test_a_trip_on_the_way_to_the_start_still_writes_the_run_folder(franky_sim: Any, tmp_path: Path) -> None:
    away = start_posture()
    away[0] += 0.3  # [rad]: the approach moves joint 1 at up to 0.5 rad/s
    sim = franky_sim(q0=away)
    out = tmp_path / "run"
    assert run(sim.host, out, "plant.joint_speed_limit=0.2") == 4
    s = summary(out)
    assert s["supervisor_trip"]["limit"] == "joint_speed_limit" and s["steps"] == 0
    assert s["orderly_stop"]["still"]  # stopped during the move, then still
    planned = s["approach"]["move_duration_s"] + 0.5  # [s]: the move and the settle
    moved = np.load(out / "approach.npz")  # the phase as far as it got, recorded
    assert 0 < len(moved["t"]) == s["approach"]["cycles"] < 1e3 * planned
    assert np.abs(moved["v"]).max() > 0.2  # it tripped on the speed limit
    assert s["robot_mode_after"] == "Idle" and mode_of(sim.host) == "Idle"


def test_from_elsewhere_the_approach_then_the_law(franky_sim: Any, tmp_path: Path) -> None:
    """The arm at the scenario's IK seed (robot.start_posture), not at q0: ruckig's move, the settle,
    the handover to the law over 50 ms, then the scenario, with no trip."""
    import tomllib

    seed = tomllib.loads(SCENARIO.read_text())["robot"]["start_posture"]
    sim = franky_sim(q0=seed)
    out = tmp_path / "run"
    assert run(sim.host, out, "simulation.duration=0.5") == 0
    s = summary(out)
    assert s["supervisor_trip"] is None and s["steps"] == 500
    assert s["approach"]["cycles"] > 1000 and s["approach"]["final_error_rad"] < 0.01
    assert len(np.load(out / "approach.npz")["t"]) == s["approach"]["cycles"]
    assert mode_of(sim.host) == "Idle"


def test_a_signal_on_the_way_to_the_start_stops_there_and_writes_the_run(
    franky_sim: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """SIGTERM at the approach's 200th cycle (sent from its log, a known robot time)."""
    import os
    import signal

    from pinforce.plants.franka.approach import ApproachLog

    add = ApproachLog.add

    def add_then_signal(self: ApproachLog, *args: Any) -> None:
        add(self, *args)
        if len(self.t) == 200:
            os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(ApproachLog, "add", add_then_signal)
    away = start_posture()
    away[0] += 0.3
    sim = franky_sim(q0=away)
    out = tmp_path / "run"
    assert run(sim.host, out) == 143
    s = summary(out)
    assert s["steps"] == 0 and s["supervisor_trip"] is None and s["orderly_stop"]["cycles"] >= 1
    assert 200 <= len(np.load(out / "approach.npz")["t"]) < 210  # stopped where the signal came
    assert s["robot_mode_after"] == "Idle" and mode_of(sim.host) == "Idle"
