"""Laying a figure out and writing it, cheaply: margins fixed in inches, the caption wrapped as it is
written, Agg directly, and PNG at a low zlib level.

Where the time of a run's figures went (issue 22, point 7): matplotlib's ``tight_layout`` measures every
text by laying the whole figure out, and ``savefig`` then draws it again; a caption with ``wrap=True``
is measured word by word at each of those draws; zlib at its default level 6 spent a fifth of the
writing. A figure here is drawn once, by ``savefig``. Its panels sit at margins given in inches
(:class:`Margins`), so a taller figure with more rows keeps the same room for titles and labels: for
a grid of ``rows`` × ``cols`` panels in a figure of W × H inches,

    axes height  h = (H − top − bottom − (rows − 1) · hgap) / rows,    hspace = hgap / h,
    axes width   w = (W − left − right − (cols − 1) · wgap) / cols,    wspace = wgap / w,

matplotlib's ``subplots_adjust`` taking the gaps as fractions of the mean panel size.
"""

from __future__ import annotations

import itertools
import textwrap
from dataclasses import dataclass, replace
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from pinforce.files import atomic

DPI = 120  # [dots per inch] of the written PNGs
PNG_OPTIONS = {"compress_level": 1}  # zlib level 1: about 1.4x the bytes of level 6, a third of its time
CAPTION_PT = 7.0  # [pt] the caption's type size
CAPTION_LINE_IN = 0.18  # [in] the room kept under the panels per line of caption
TICK_ROOM_IN = 0.25  # [in] a tick's length, and the pads around its label and the axis label
CHAR_WIDTH_EM = 0.56  # an upper bound of DejaVu Sans' mean character width, in em, for wrapping


@dataclass(frozen=True)
class Margins:
    """The room around and between a figure's panels [in]: ``top`` holds a two-line title, ``left`` two
    lines of y label beside the tick labels, ``bottom`` the x tick labels and label, ``hgap`` and
    ``wgap`` what separates rows (a one-line panel title at most) and columns (the y labels of the
    panel on the right)."""

    left: float = 0.95
    right: float = 0.2
    top: float = 0.62
    bottom: float = 0.58
    hgap: float = 0.22
    wgap: float = 0.95


def lay_out(fig: Figure, margins: Margins, caption: str | None = None) -> int:
    """Place the panels of ``fig``'s grid at ``margins`` (the caption's room added under them) and write
    the caption, wrapped to the figure's width, in small grey type at its foot; its number of lines."""
    W, H = fig.get_figwidth(), fig.get_figheight()
    text = None
    if caption is not None:
        chars = int((W - 0.1) * 72.0 / (CHAR_WIDTH_EM * CAPTION_PT))  # characters that fit on a line
        text = textwrap.fill(caption, width=chars)
    lines = text.count("\n") + 1 if text is not None else 0
    place(fig, margins, lines)
    if text is not None:
        fig.text(0.05 / W, 0.04 / H, text, fontsize=CAPTION_PT, color="0.3", va="bottom")
    return lines


def place(fig: Figure, margins: Margins, caption_lines: int = 0) -> None:
    """Place the panels of ``fig``'s grid at ``margins``, ``caption_lines`` lines of caption under them
    (the formula of the module)."""
    W, H = fig.get_figwidth(), fig.get_figheight()
    bottom = margins.bottom + CAPTION_LINE_IN * caption_lines
    grid = fig.axes[0].get_gridspec()
    if grid is None:
        raise ValueError("a figure laid out by lay_out has its panels on a grid (Figure.subplots)")
    rows, cols = grid.get_geometry()
    h = (H - margins.top - bottom - (rows - 1) * margins.hgap) / rows
    w = (W - margins.left - margins.right - (cols - 1) * margins.wgap) / cols
    fig.subplots_adjust(
        left=margins.left / W,
        right=1.0 - margins.right / W,
        top=1.0 - margins.top / H,
        bottom=bottom / H,
        hspace=margins.hgap / h,
        wspace=margins.wgap / w,
    )


def save(
    fig: Figure,
    path: Path,
    caption: str | None = None,
    margins: Margins = Margins(),
    apart: Axes | None = None,
) -> None:
    """Lay ``fig`` out (:func:`lay_out`), keep the x tick labels of ``apart`` (a panel of equal aspect,
    whose width follows its data) from overlapping, upright if fewer ticks do not do (with the room
    they take under the panels), and write it to ``path`` atomically as PNG."""
    lines = lay_out(fig, margins, caption)
    if apart is not None and not ticks_apart(fig, apart):
        apart.tick_params(axis="x", labelrotation=90)  # still too narrow: upright labels
        bottom = upright_room(fig, apart)
        if bottom > margins.bottom:
            place(fig, replace(margins, bottom=bottom), lines)
    with atomic(path) as tmp:
        fig.savefig(tmp, dpi=DPI, pil_kwargs=PNG_OPTIONS)


def upright_room(fig: Figure, ax: Axes) -> float:
    """The room under ``ax`` [in] its x tick labels and axis label take: the tallest label, the axis
    label's height, and the ticks' length and pads (:data:`TICK_ROOM_IN`)."""
    renderer = FigureCanvasAgg(fig).get_renderer()
    labels = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
    tallest = max((t.get_window_extent(renderer).height for t in labels), default=0.0)
    axis_label = ax.xaxis.label.get_window_extent(renderer).height if ax.get_xlabel() else 0.0
    return (tallest + axis_label) / fig.dpi + TICK_ROOM_IN


def ticks_apart(fig: Figure, ax: Axes) -> bool:
    """Fewer x ticks on ``ax`` until no two of their labels overlap (labels such as −0.175 in a panel
    that equal aspect made narrow); whether that was achieved. Only the panel's box (its aspect) and its
    x tick labels are laid out, not the figure."""
    renderer = FigureCanvasAgg(fig).get_renderer()
    ax.apply_aspect()
    for bins in (None, 5, 4, 3, 2):
        if bins is not None:
            ax.xaxis.set_major_locator(MaxNLocator(nbins=bins))
        labels = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
        boxes = [t.get_window_extent(renderer) for t in labels]
        if not any(a.overlaps(b) for a, b in itertools.pairwise(boxes)):
            return True
    return False
