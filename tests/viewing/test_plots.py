"""The figures of a run, as write_outputs draws them: titled with the law actually run, Fig. 2 with one
line per declared per-joint term, Fig. 3 with a panel per scalar or per-axis term.

Figure.savefig is replaced by a recorder, so the figures are inspected and never rendered.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import pinforce
from helpers import PAPER, ROOT
from pinforce.scenario.run import FIGURES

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
    )


@pytest.fixture
def draw(monkeypatch: pytest.MonkeyPatch, tmp_path: Path):
    """``draw(path, environment, overrides)``: the first 0.05 s of a scenario through write_outputs;
    returns its set-up, its result and the figures it saved, by file name."""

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
        assert len(drawn) == len(FIGURES)
        saved = {name: drawn[int((out / name).read_text())] for name in FIGURES}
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
    assert sorted(legend) == sorted(["desired $X_d$", "end effector $X$", "start", "end", *shaded])


@pytest.mark.parametrize("law", ["robust", "force-position"])
def test_fig3_shows_the_force_target(draw, law: str) -> None:
    """Dashed: nominal stiffness x depth (100 N/m x 5 cm) for law (8), the setpoint 5 N for force/position."""
    from pinforce.simulation.metrics import force_target

    setup, result, figures = draw(overrides={"controller.type": law})
    force_panel = figures["fig3_error_force.png"]
    assert force_panel.lines[1] == ["|F|", "target"] and force_panel.legends[1] == ["|F|", "target"]
    np.testing.assert_allclose(force_panel.ydata[1][1], force_target(result, setup))
    np.testing.assert_allclose(force_panel.ydata[1][1], 5.0)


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
