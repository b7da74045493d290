"""Fixed margins: the panels sit where the margins in inches put them, whatever the figure's size; the
wrapped caption fits the figure's width as drawn; a narrow equal-aspect panel's tick labels are thinned
until they do not overlap; the PNG is written atomically."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pinforce.viewing.canvas import CAPTION_LINE_IN, Margins, lay_out, save, ticks_apart
from pinforce.viewing.plots import PAPER_FIG1, PAPER_FIG2

CAPTION = " ".join(["The paper states no numbers to set beside this figure, in words only."] * 4)


@pytest.mark.parametrize(
    ("size", "rows", "cols"), [((7.0, 6.0), 3, 1), ((10.0, 4.4), 1, 2), ((7.0, 9.0), 4, 2)]
)
@pytest.mark.parametrize("caption", [None, CAPTION])
def test_the_panels_sit_at_the_margins_in_inches(
    size: tuple[float, float], rows: int, cols: int, caption
) -> None:
    fig = Figure(figsize=size)
    axs = np.atleast_2d(fig.subplots(rows, cols, squeeze=False))
    m = Margins(left=0.9, right=0.3, top=0.7, bottom=0.5, hgap=0.4, wgap=1.1)
    lay_out(fig, m, caption)
    W, H = size
    boxes = [[ax.get_position() for ax in row] for row in axs]  # in figure fractions
    lines = fig.texts[0].get_text().count("\n") + 1 if caption else 0
    bottom = m.bottom + lines * CAPTION_LINE_IN
    tol = 1e-9 * max(W, H)
    assert boxes[0][0].x0 * W == pytest.approx(m.left, abs=tol)
    assert (1.0 - boxes[0][-1].x1) * W == pytest.approx(m.right, abs=tol)
    assert (1.0 - boxes[0][0].y1) * H == pytest.approx(m.top, abs=tol)
    assert boxes[-1][0].y0 * H == pytest.approx(bottom, abs=tol)
    for upper, lower in itertools.pairwise(row[0] for row in boxes):
        assert (upper.y0 - lower.y1) * H == pytest.approx(m.hgap, abs=tol)
    for left, right in itertools.pairwise(boxes[0]):
        assert (right.x0 - left.x1) * W == pytest.approx(m.wgap, abs=tol)
    heights = {round(b.height * H, 9) for row in boxes for b in row}
    assert len(heights) == 1  # equal rows


@pytest.mark.parametrize("width", [7.0, 10.0, 4.0])
@pytest.mark.parametrize("caption", [PAPER_FIG1, PAPER_FIG2, CAPTION])
def test_the_wrapped_caption_fits_under_the_panels_as_drawn(width: float, caption: str) -> None:
    fig = Figure(figsize=(width, 5.0), dpi=120)
    ax = fig.subplots()
    lay_out(fig, Margins(), caption)
    (text,) = fig.texts
    assert " ".join(text.get_text().split()) == caption
    renderer = FigureCanvasAgg(fig).get_renderer()
    box = text.get_window_extent(renderer)
    assert box.x0 >= 0.0 and box.x1 <= fig.bbox.width
    lines = text.get_text().count("\n") + 1
    assert box.y0 >= 0.0 and box.y1 <= lines * CAPTION_LINE_IN * fig.dpi  # in the room kept for it
    assert ax.get_position().y0 * 5.0 == pytest.approx(Margins().bottom + lines * CAPTION_LINE_IN)


def _narrow_panel(stretch: float) -> tuple[Figure, Axes]:
    """A path panel beside a wider one, its ellipse ``stretch`` times taller than wide, at equal aspect."""
    fig = Figure(figsize=(10.0, 4.4), dpi=120)
    ax, _ = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.3]})
    s = np.linspace(0.0, 2 * np.pi, 100)
    ax.plot(-0.1 + 0.08 * np.cos(s), stretch * 0.08 * np.sin(s))
    ax.set_aspect("equal")
    lay_out(fig, Margins(left=0.85, wgap=1.0))
    return fig, ax


def _overlapping(fig: Figure, ax: Axes) -> bool:
    """Whether two of ``ax``'s x tick labels overlap as the figure is drawn."""
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    labels = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
    assert len(labels) >= 2
    boxes = [t.get_window_extent(renderer) for t in labels]
    return any(a.overlaps(b) for a, b in itertools.pairwise(boxes))


@pytest.mark.parametrize("stretch", [2.5, 3.0])
def test_a_narrow_equal_aspect_panels_ticks_are_thinned_until_apart(stretch: float) -> None:
    assert _overlapping(*_narrow_panel(stretch))  # matplotlib's own ticks
    fig, ax = _narrow_panel(stretch)
    assert ticks_apart(fig, ax)
    assert not _overlapping(fig, ax)


def test_save_writes_a_png_and_nothing_else(tmp_path: Path) -> None:
    fig = Figure(figsize=(4.0, 3.0))
    fig.subplots().plot([0.0, 1.0], [1.0, 0.0])
    save(fig, tmp_path / "f.png", CAPTION)
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_upright_tick_labels_get_room_above_the_axis_label_and_the_caption(tmp_path: Path) -> None:
    """A panel too narrow for any number of ticks side by side (a flat path of 0.15 m at x = 0.1495 to
    0.15, as a short UR5 run draws): upright labels, and the panels raised so that the labels, the axis
    label and the caption do not overlap as drawn."""
    fig = Figure(figsize=(10.0, 4.4), dpi=120)
    ax, side = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.3]})
    ax.plot([0.1495, 0.15, 0.1499], [0.0, 0.0145, 0.007])
    ax.set_aspect("equal")
    ax.set_xlabel("u = (1, 0, 0) [m]")
    side.plot([0.0, 1.0], [0.0, 1.0])
    save(fig, tmp_path / "f.png", PAPER_FIG1, Margins(left=0.85, wgap=1.0), apart=ax)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    labels = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
    assert labels and all(t.get_rotation() == 90.0 for t in labels)
    lowest_tick = min(t.get_window_extent(renderer).y0 for t in labels)
    axis_label = ax.xaxis.label.get_window_extent(renderer)
    (caption,) = fig.texts
    assert axis_label.y1 <= lowest_tick
    assert caption.get_window_extent(renderer).y1 <= axis_label.y0
