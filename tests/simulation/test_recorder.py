"""The recorder: an array per declared term, of its declared size; V only with a Lyapunov function."""

from __future__ import annotations

import numpy as np

import pinforce
from pinforce.control.base import ControlOutput, Term
from pinforce.simulation.recorder import Recorder
from pinforce.simulation.result import ARRAYS

Q0 = np.array([0.8284, -1.1076, -0.6312])  # near the paper's start posture
TERMS = (
    Term("per_joint", "N·m", "a term per joint"),
    Term("per_axis", "m/s", "a term per task axis", "p"),
    Term("scalar", "", "a scalar term", "1"),
)


class Counting(pinforce.Controller):
    """U = 0; its three terms hold the number of the call, so each recorded row can be checked."""

    TERMS = TERMS

    def __init__(self, n: int, p: int) -> None:
        self.n, self.p, self.calls = n, p, 0

    def compute(self, state, ref) -> ControlOutput:
        k = float(self.calls)
        self.calls += 1
        return ControlOutput(np.zeros(self.n), (np.full(self.n, k), np.full(self.p, 10 * k), 100 * k))


def _loop(robot) -> pinforce.ClosedLoop:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    return pinforce.ClosedLoop(robot, Counting(robot.n, robot.p), env, pinforce.CircleArc())


def test_one_array_per_declared_term_of_its_declared_size(robot) -> None:
    rec = Recorder(7, robot, TERMS)
    assert rec.term_names == ("per_joint", "per_axis", "scalar")
    assert [a.shape for a in rec.terms] == [(7, 3), (7, 2), (7,)]  # n = 3 joints, p = 2 task axes
    assert rec.V is None  # no Lyapunov function, no V
    for name, shape in (("t", (7,)), ("q", (7, 3)), ("v", (7, 3)), ("U", (7, 3))):
        assert getattr(rec, name).shape == shape, name
    for name in ("X", "Xdot", "Xd", "Xd_dot", "F"):
        assert getattr(rec, name).shape == (7, 2), name
    assert Recorder(7, robot, ()).terms == ()


def test_rows_are_written_in_order_and_cut_to_the_count(robot) -> None:
    loop = _loop(robot)
    rec = Recorder(10, robot, loop.controller.terms)
    v = np.array([0.1, -0.2, 0.3])
    for k in range(4):
        t = 0.1 * k
        rec.record(t, Q0, v, loop.evaluate(t, Q0, v))
    res = rec.result(1e-3, "rk4", "completed", "", 0.5)
    assert isinstance(res, pinforce.Result) and res.V is None and "V" not in res.arrays()
    assert all(len(getattr(res, name)) == 4 for name in ARRAYS)
    np.testing.assert_array_equal(res.t, [0.1 * k for k in range(4)])
    np.testing.assert_array_equal(res.terms["per_joint"], np.repeat([[0.0], [1.0], [2.0], [3.0]], 3, axis=1))
    np.testing.assert_array_equal(
        res.terms["per_axis"], np.repeat([[0.0], [10.0], [20.0], [30.0]], 2, axis=1)
    )
    np.testing.assert_array_equal(res.terms["scalar"], [0.0, 100.0, 200.0, 300.0])
    np.testing.assert_array_equal(res.Xd[2], pinforce.CircleArc().sample(0.2).Xd)
    assert (res.dt, res.integrator, res.status, res.wall_time_s) == (1e-3, "rk4", "completed", 0.5)


def test_v_is_recorded_only_with_a_lyapunov_function(robot, paper_gains) -> None:
    loop = _loop(robot)
    lyapunov = pinforce.Lyapunov(paper_gains.Kp, paper_gains.Kv, paper_gains.K, loop.environment)
    rec = Recorder(5, robot, loop.controller.terms, lyapunov)
    assert rec.V is not None and rec.V.shape == (5,) and np.all(np.isnan(rec.V))  # not yet written
    v = np.array([0.4, 0.0, -0.5])
    for k in range(3):
        rec.record(0.2 * k, Q0, v, loop.evaluate(0.2 * k, Q0, v))
    res = rec.result(1e-3, "rk4", "completed", "", 0.0)
    X = robot.position(Q0)
    expected = [
        robot.kinetic_energy(Q0, v) + 0.5 * (X - xd) @ lyapunov.K1 @ (X - xd)
        for xd in (pinforce.CircleArc().sample(0.2 * k).Xd for k in range(3))
    ]
    assert res.V is not None and res.V.shape == (3,) and "V" in res.arrays()
    np.testing.assert_allclose(res.V, expected, rtol=1e-12)


def test_a_recorder_given_the_reference_ahead_keeps_it_and_writes_the_rest(robot) -> None:
    loop = _loop(robot)
    times = 0.1 * np.arange(3)
    grid = loop.trajectory.sample_many(times)
    rec = Recorder(3, robot, loop.controller.terms, reference=(times, grid))
    v = np.array([0.1, -0.2, 0.3])
    for k, t in enumerate(times):
        rec.write(Q0, v, loop.evaluate(t, Q0, v, None, grid.at(k)))
    res = rec.result(1e-3, "euler", "completed", "", 0.0)
    np.testing.assert_array_equal(res.t, times)
    np.testing.assert_array_equal(res.Xd, grid.Xd)
    np.testing.assert_array_equal(res.X, np.repeat(robot.position(Q0)[None], 3, axis=0))
    assert res.Xd.flags.writeable  # the result's own copy, not the shared grid
