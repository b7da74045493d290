"""The figures of a run, as write_outputs draws them: titled with the law actually run, Fig. 2 with one
line per declared per-joint term, Fig. 3 with a panel per scalar or per-axis term, and a pose task's
orientation error (fig6_orientation.png) only for a pose task.

Figure.savefig is replaced by a recorder, so the figures are inspected and never rendered.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import pinforce
from helpers import PAPER, POSE_TURN, ROOT, UR5_POSE
from pinforce.scenario.folder import ORIENTATION_FIGURE
from pinforce.scenario.run import FIGURES
from pinforce.viewing import plots

LAWS = {  # controller type: the title its figures carry
    "robust": "law (8)",
    "pd": "PD control (law (8) with K = 0)",
    "impedance": "impedance control",
    "sliding-mode": "sliding-mode control",
    "force-position": "force/position control",
}


@dataclass
class Drawn:
    """What one saved figure shows, axes by axes."""

    titles: list[str]  # each axes' title, white space collapsed ("" for none)
    lines: list[list[str]]  # each axes' line labels
    ydata: list[list[np.ndarray]]  # each axes' lines' values
    ylabels: list[str]
    legends: list[list[str]]  # each axes' legend entries
    texts: list[str]  # the figure's own texts (a caption), its wrapping undone

    @property
    def title(self) -> str:
        return " ".join(t for t in self.titles if t)


def _drawn(fig: Figure) -> Drawn:
    axes = fig.get_axes()
    return Drawn(
        titles=[" ".join(ax.get_title().split()) for ax in axes],
        lines=[[line.get_label() for line in ax.get_lines()] for ax in axes],
        ydata=[[np.asarray(line.get_ydata()) for line in ax.get_lines()] for ax in axes],
        ylabels=[ax.get_ylabel() for ax in axes],
        legends=[
            [t.get_text() for t in ax.get_legend().get_texts()] if ax.get_legend() else [] for ax in axes
        ],
        texts=[" ".join(t.get_text().split()) for t in fig.texts],
    )


@pytest.fixture
def draw(monkeypatch: pytest.MonkeyPatch, tmp_path: Path):
    """``draw(path, environment, overrides)``: the first 0.05 s of a scenario through write_outputs;
    returns its set-up, its result and the figures it saved, by file name (FIGURES and any other)."""

    def run(
        path: Path = PAPER, environment: str | None = None, overrides: dict[str, object] | None = None
    ) -> tuple[pinforce.Setup, pinforce.Result, dict[str, Drawn]]:
        drawn: list[Drawn] = []

        def savefig(fig: Figure, fname: str | Path, *args: object, **kwargs: object) -> None:
            """Record the figure; write its number in place of the picture (the file may be renamed)."""
            drawn.append(_drawn(fig))
            Path(fname).write_text(str(len(drawn) - 1))

        monkeypatch.setattr(Figure, "savefig", savefig)
        changes = {"simulation.duration": 0.05, **(overrides or {})}
        setup = pinforce.build(pinforce.load_scenario(path, environment, overrides=changes))
        result = pinforce.run_simulation(setup)
        assert result.status == "completed", result.message
        out = pinforce.write_outputs(result, setup, tmp_path / "out")
        saved = {p.name: drawn[int(p.read_text())] for p in out.glob("*.png")}
        assert len(saved) == len(drawn) and set(FIGURES) <= set(saved)
        return setup, result, saved

    return run


@pytest.mark.parametrize("law", sorted(LAWS))
def test_each_figure_is_titled_with_the_law_run(draw, law: str) -> None:
    setup, _, figures = draw(overrides={"controller.type": law})
    title = LAWS[law]
    assert setup.controller.label == title
    fig1, fig2, fig3, fig4 = (figures[name] for name in FIGURES)
    assert fig1.title == f"End-effector path (Fig. 1) under {title}"
    assert fig2.title == f"Joint torques (Fig. 2) of {title}"
    assert fig3.title == f"Tracking error, contact force and the terms of {setup.scenario.name}: {title}"
    assert fig4.title == f"Joints, with their limits dashed under {title}"
    if law not in ("robust", "pd"):
        assert not any("law (8)" in figures[name].title for name in FIGURES)


def test_an_impedance_runs_figures_say_impedance_control(draw) -> None:
    _, _, figures = draw(overrides={"controller.type": "impedance"})
    for name in FIGURES:
        assert "impedance control" in figures[name].title and "law (8)" not in figures[name].title, name


@pytest.mark.parametrize("law", sorted(LAWS))
def test_fig2_plots_one_line_per_declared_per_joint_term(draw, law: str) -> None:
    setup, result, figures = draw(overrides={"controller.type": law})
    joint_terms = [term.name for term in setup.controller.terms if term.size == "n"]
    assert joint_terms, "every law declares at least one per-joint term"
    fig2 = figures["fig2_control.png"]
    assert len(fig2.lines) == setup.robot.n == 3
    for i, (labels, ydata) in enumerate(zip(fig2.lines, fig2.ydata, strict=True)):
        assert labels == ["U", *joint_terms]
        np.testing.assert_array_equal(ydata[0], result.U[:, i])
        for name, values in zip(joint_terms, ydata[1:], strict=True):
            np.testing.assert_array_equal(values, result.terms[name][:, i])
    assert fig2.legends[0] == ["U", *joint_terms]


@pytest.mark.parametrize("law", sorted(LAWS))
def test_fig3_has_a_panel_per_scalar_or_per_axis_term(draw, law: str) -> None:
    setup, result, figures = draw(overrides={"controller.type": law})
    shown = [term for term in setup.controller.terms if term.size in ("1", "p", "task")]
    fig3 = figures["fig3_error_force.png"]
    assert fig3.ylabels[:2] == ["|Xd − X| [mm]", "|F| [N]"]
    assert fig3.ylabels[2:] == [f"{t.name} [{t.unit}]" if t.unit else t.name for t in shown]
    for term, ydata in zip(shown, fig3.ydata[2:], strict=True):
        values = result.terms[term.name].reshape(len(result.t), -1)
        assert (
            len(ydata)
            == values.shape[1]
            == {"p": setup.robot.p, "task": setup.robot.task_dim}.get(term.size, 1)
        )
        for j, line in enumerate(ydata):
            np.testing.assert_array_equal(line, values[:, j])


def test_law_8s_terms(draw) -> None:
    """Law (8): U_pd and U_robust beside U in Fig. 2, σ (9) in Fig. 3."""
    _, _, figures = draw()
    assert figures["fig2_control.png"].lines[0] == ["U", "U_pd", "U_robust"]
    assert figures["fig3_error_force.png"].ylabels[2:] == ["sigma [m/s]"]
    assert all("law (8)" in figures[name].title for name in FIGURES)


def test_a_decorators_term_and_title_reach_the_figures(draw) -> None:
    """The null-space posture term adds U_null to Fig. 2 and its words to every title."""
    setup, _, figures = draw(ROOT / "examples" / "scenarios" / "paper_nullspace.toml")
    title = setup.controller.label
    assert title.startswith("law (8)") and "null-space" in title
    assert figures["fig2_control.png"].lines[0] == ["U", "U_pd", "U_robust", "U_null"]
    for name in FIGURES:
        assert figures[name].title.endswith(title), name


@pytest.mark.parametrize(
    ("environment", "shaded"), [("wall", ["circular wall (solid)", "its surface"]), ("none", [])]
)
def test_fig1_shades_the_environments_solid_side_and_draws_its_surface(
    draw, environment: str, shaded: list[str]
) -> None:
    _, _, figures = draw(environment=environment)
    legend = figures["fig1_path.png"].legends[0]
    assert sorted(legend) == sorted(["desired Xd", "end effector X", "start", "end", *shaded])


@pytest.mark.parametrize(
    ("law", "dashed"), [("robust", plots.EXPECTED_FORCE), ("force-position", plots.FORCE_SETPOINT)]
)
def test_fig3_shows_the_force_target(draw, law: str, dashed: str) -> None:
    """Dashed: nominal stiffness x depth (100 N/m x 5 cm) for law (8), the force a designer expects and
    no setpoint of the law, labelled so; the setpoint 5 N for force/position control, labelled a setpoint."""
    from pinforce.simulation.metrics import force_target

    setup, result, figures = draw(overrides={"controller.type": law})
    force_panel = figures["fig3_error_force.png"]
    assert force_panel.lines[1] == ["|F|", dashed] and force_panel.legends[1] == ["|F|", dashed]
    assert ("setpoint of the law" in dashed) == (law == "force-position")
    assert "expected" in dashed or law == "force-position"
    np.testing.assert_allclose(force_panel.ydata[1][1], force_target(result, setup))
    np.testing.assert_allclose(force_panel.ydata[1][1], 5.0)


def test_the_shading_after_the_motion_is_named_in_each_figures_legend(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """The motion ends at 0.6 s of a 1 s run: Fig. 2, 3, 4 and 6 shade the rest and say what it is."""
    saved: list[Figure] = []
    monkeypatch.setattr(plots, "_save", lambda fig, *args, **kwargs: saved.append(fig))
    t = np.linspace(0.0, 1.0, 11)
    two, three = np.ones((len(t), 2)), np.full((len(t), 3), 0.01)
    result = pinforce.Result(
        t, three, three, two, two, two, two, three, two, 0.1, "rk4", orientation_error=three
    )
    names, limits = ["a", "b", "c"], (np.full(3, -1.0), np.full(3, 1.0))
    plots.plot_torques(result, names, [], tmp_path / "2.png", "a law", motion_end=0.6)
    plots.plot_error_force(result, [], tmp_path / "3.png", "a law", np.full(len(t), 2.0), 0.6)
    plots.plot_joints(result, names, limits, None, tmp_path / "4.png", "a law", 0.6)
    plots.plot_orientation(result, "xyz", tmp_path / "6.png", "a law", 0.6)
    named = "shaded: after the motion (t > 0.6 s), settling"
    for fig in saved:
        legends = [
            [t.get_text() for t in ax.get_legend().get_texts()] for ax in fig.get_axes() if ax.get_legend()
        ]
        assert any(named in legend for legend in legends), legends
    saved.clear()
    plots.plot_torques(result, names, [], tmp_path / "2.png", "a law", motion_end=1.0)  # nothing after
    assert [t.get_text() for t in saved[0].get_axes()[0].get_legend().get_texts()] == ["U"]


@pytest.mark.parametrize(
    "path", [PAPER, ROOT / "examples" / "scenarios" / "ur5_table.toml"], ids=["2-D", "3-D"]
)
def test_fig1_and_fig2_say_that_the_paper_states_no_numbers(draw, path: Path) -> None:
    """Section 4 describes its Fig. 1 (path) and Fig. 2 (torques) in words only: the captions say so."""
    if path != PAPER:
        pytest.importorskip("example_robot_data")
    _, _, figures = draw(path)
    assert figures["fig1_path.png"].texts == [plots.PAPER_FIG1]
    assert figures["fig2_control.png"].texts == [plots.PAPER_FIG2]
    assert "no numbers" in plots.PAPER_FIG1 and "no values" in plots.PAPER_FIG2


@pytest.mark.parametrize(
    ("radius", "stretch"), [(0.08, 1.0), (0.08, 0.3), (0.02, 3.5), (0.2, 5.0), (0.7, 2.5)]
)
def test_a_3d_paths_tick_labels_do_not_overlap(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, radius: float, stretch: float
) -> None:
    """Rendered: the bounding boxes of the x tick labels do not intersect, for circles and ellipses
    (``stretch`` times taller than wide, which narrows the equal-aspect panel). Matplotlib's own ticks
    overlap for the last four but one (nine labels from −0.175 to 0.025 for the flat 0.08 m ellipse); a
    fixed 5 ticks still overlapped for the one of 0.7 m."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    saved: list[Figure] = []
    save = plots._save
    monkeypatch.setattr(
        plots, "_save", lambda fig, *args, **kwargs: (saved.append(fig), save(fig, *args, **kwargs))
    )
    s = np.linspace(0.0, 2 * np.pi, 200)
    X = np.c_[0.45 + radius * np.cos(s), stretch * radius * np.sin(s), np.full(len(s), 0.2)]
    zeros = np.zeros_like(X)
    result = pinforce.Result(s, zeros, zeros, X, zeros, X, zeros, zeros, zeros, 0.01, "rk4")
    plots.plot_path_in_plane(result, None, _NoSurface(), tmp_path / "fig1_path.png", "law (8)")
    (fig,) = saved
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    for ax in fig.get_axes():  # the path in its plane, and the height against time
        labels = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
        boxes = [t.get_window_extent(renderer) for t in labels]
        assert len(boxes) >= 3
        for left, right in itertools.pairwise(boxes):
            assert not left.overlaps(right), [t.get_text() for t in labels]


class _NoSurface:
    """An environment without a surface, as far as Fig. 1 asks."""

    title = "no environment"

    def penetration(self, X: np.ndarray) -> None:
        return None


def test_no_force_target_without_a_surface(draw) -> None:
    _, _, figures = draw(environment="none")
    assert figures["fig3_error_force.png"].lines[1] == ["|F|"]


def test_fig4_shows_each_joint_against_its_limits_and_the_self_motion(draw) -> None:
    setup, result, figures = draw()
    fig4 = figures["fig4_joints.png"]
    names = [setup.robot.model.names[j] for j in range(1, setup.robot.model.njoints)]
    q_lines = [label for label in fig4.lines[0] if not label.startswith("_")]
    assert q_lines == names and fig4.legends[0] == names
    lower, upper = setup.robot.position_limits
    dashed = [y for label, y in zip(fig4.lines[0], fig4.ydata[0], strict=True) if label.startswith("_")]
    bounds = sorted(float(y[0]) for y in dashed)  # the limit lines
    assert bounds == sorted(float(b) for b in [*lower, *upper] if np.isfinite(b))
    for i, values in enumerate(fig4.ydata[1]):
        np.testing.assert_array_equal(values, result.v[:, i])
    assert fig4.ylabels == ["q [rad]", "q̇ [rad/s]", "|(I − J⁺J) q̇|\n[rad/s]"]  # planar3 is redundant


def test_a_3d_tasks_path_is_drawn_in_its_plane(draw) -> None:
    pytest.importorskip("example_robot_data")
    _, _, figures = draw(ROOT / "examples" / "scenarios" / "ur5_table.toml")
    fig1 = figures["fig1_path.png"]
    assert fig1.titles[0] == "Path in its plane (Fig. 1) under law (8) with the null-space posture term"
    assert "plane wall (solid)" in fig1.legends[1]


@pytest.mark.parametrize(
    ("path", "overrides"),
    [(UR5_POSE, {}), (UR5_POSE, POSE_TURN)],  # R_d held; R_d turning, the tool lagging
    ids=["held", "turning"],
)
def test_a_pose_task_draws_its_orientation_error(draw, path: Path, overrides: dict[str, object]) -> None:
    """fig6_orientation.png: the angle of R_d Rᵀ as recorded, and its three world-aligned components of
    log(R_d Rᵀ), in degrees."""
    pytest.importorskip("example_robot_data")
    setup, result, figures = draw(path, overrides=overrides)
    assert setup.robot.rotation_axes == "xyz" and result.orientation_error is not None
    assert set(figures) == {*FIGURES, ORIENTATION_FIGURE}
    fig6 = figures[ORIENTATION_FIGURE]
    assert fig6.title == f"Orientation error (pose task) of ur5_table_pose: {setup.controller.label}"
    assert fig6.ylabels == ["∠(R_d Rᵀ) [deg]", "log(R_d Rᵀ) [deg]"]
    (angle,) = fig6.ydata[0]
    np.testing.assert_array_equal(angle, np.degrees(result.orientation_angle))
    assert fig6.lines[1][:3] == ["about world x", "about world y", "about world z"]
    assert fig6.legends[1] == fig6.lines[1][:3]
    for i, line in enumerate(fig6.ydata[1][:3]):
        np.testing.assert_array_equal(line, np.degrees(result.orientation_error[:, i]))
    if overrides:
        assert angle.max() > 0.5  # the turning tool lags by half a degree or more


@pytest.mark.parametrize("scenario", ["paper.toml", "ur5_table.toml"])
def test_a_position_task_draws_no_orientation_figure(draw, scenario: str) -> None:
    """Position-only runs, the 6-joint UR5's too, record no orientation error and draw figures 1 to 4."""
    if scenario.startswith("ur5"):
        pytest.importorskip("example_robot_data")
    setup, result, figures = draw(ROOT / "examples" / "scenarios" / scenario)
    assert setup.robot.rotation_axes == "" and result.orientation_error is None
    assert set(figures) == set(FIGURES)


def test_the_orientation_figure_dots_the_axes_not_held_and_shades_the_settling(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """A task holding only some rotation axes: the others' components dotted and named so; the time after
    the motion shaded as in Fig. 3."""
    saved: list[Figure] = []
    monkeypatch.setattr(plots, "_save", lambda fig, *args, **kwargs: saved.append(fig))
    t = np.linspace(0.0, 1.0, 11)
    e_R = np.stack([0.01 * t, -0.02 * t, 0.03 * t], axis=1)
    zeros = np.zeros((len(t), 3))
    result = pinforce.Result(
        t, zeros, zeros, zeros, zeros, zeros, zeros, zeros, zeros, 0.1, "euler", orientation_error=e_R
    )
    plots.plot_orientation(result, "xy", tmp_path / ORIENTATION_FIGURE, "a pose task", motion_end=0.6)
    (fig,) = saved
    top, bottom = fig.get_axes()
    labels = [line.get_label() for line in bottom.get_lines()][:3]
    assert labels == ["about world x", "about world y", "about world z (not held)"]
    assert [line.get_linestyle() for line in bottom.get_lines()][:3] == ["-", "-", ":"]
    np.testing.assert_allclose(top.get_lines()[0].get_ydata(), np.degrees(np.linalg.norm(e_R, axis=1)))
    for ax in (top, bottom):
        (span,) = ax.patches
        assert span.get_x() == pytest.approx(0.6) and span.get_width() == pytest.approx(0.4)


def test_the_orientation_figure_needs_a_pose_task(tmp_path: Path) -> None:
    t, zeros = np.linspace(0.0, 1.0, 3), np.zeros((3, 3))
    result = pinforce.Result(t, zeros, zeros, zeros, zeros, zeros, zeros, zeros, zeros, 0.1, "euler")
    with pytest.raises(ValueError, match="not a pose task"):
        plots.plot_orientation(result, "xyz", tmp_path / ORIENTATION_FIGURE, "a position task")
