"""The sweep's report: one self-contained HTML page, figures embedded as base64 PNGs.

For each ``[[part]]`` of the spec, its ``report`` table says what to draw:

- ``kind = "lines"`` (default): each of ``metrics`` against ``x``, one line per
  value of ``series``; diverged runs are marked with a cross;
- ``kind = "boundary"``: the runs in the (``x``, ``y``) plane, measured
  divergence (cross) against condition (10) (colour, and its boundary
  margin = 0 as a line), with the count of runs where they disagree.

Then a table of the part's runs.
"""

from __future__ import annotations

import base64
import html
import io
import math
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

from pinforce.files import write_text

if TYPE_CHECKING:
    from pinforce.study.outcome import SweepOutcome
    from pinforce.study.spec import Part, SweepSpec

DEFAULT_METRICS = ("rms_error_m", "rms_force_error_n")
TABLE_METRICS = (
    "controller_title",
    "diverged",
    "rms_error_m",
    "max_error_m",
    "rms_force_error_n",
    "peak_torque_nm",
    "time_saturated",
    "chattering_nm_per_s",
    "condition_10_margin",
)
UNITS = {
    "rms_error_m": ("rms tracking error", 1e3, "mm"),
    "max_error_m": ("max tracking error", 1e3, "mm"),
    "final_error_m": ("final tracking error", 1e3, "mm"),
    "rms_force_error_n": ("rms force error", 1.0, "N"),
    "max_force_error_n": ("max force error", 1.0, "N"),
    "final_force_error_n": ("final force error", 1.0, "N"),
    "rms_force_n": ("rms force", 1.0, "N"),
    "peak_torque_nm": ("peak torque", 1.0, "N·m"),
    "time_saturated": ("time saturated", 100.0, "%"),
    "chattering_nm_per_s": ("total variation of U", 1.0, "N·m/s"),
}


def _png(fig: Any) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _scalar(v: Any) -> float | None:
    if isinstance(v, bool):
        return None
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v):
        return float(v[0])  # a per-axis value: plot against its first axis
    return None


def _lines(part: Part, rows: list[dict[str, Any]]) -> str:
    rep = part.report
    x = rep.get("x") or (next(iter(part.grid)) if part.grid else next(iter(part.random), None))
    if x is None:
        return ""
    series = rep.get("series")
    metrics = rep.get("metrics") or list(DEFAULT_METRICS)
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(str(r.get(series, "")) if series else "", []).append(r)
    xs_all = [r.get(x) for r in rows]
    numeric = all(_scalar(v) is not None for v in xs_all)
    cats = sorted({str(v) for v in xs_all}) if not numeric else []
    fig = Figure(figsize=(5.2 * len(metrics), 3.8))
    axes = fig.subplots(1, len(metrics), squeeze=False)
    for ax, metric in zip(axes[0], metrics, strict=True):
        label, scale, unit = UNITS.get(metric, (metric, 1.0, ""))
        for name, group in groups.items():
            pts = sorted(
                (((_scalar(r.get(x)) if numeric else cats.index(str(r.get(x)))), r) for r in group),
                key=lambda p: float(p[0] or 0.0),
            )
            xv = np.array([p[0] for p in pts], dtype=float)
            yv = np.array([_num(p[1].get(metric)) * scale for p in pts])
            (line,) = ax.plot(xv, yv, "o-", label=name or None, ms=4)
            bad = np.array([p[1].get("diverged") is True for p in pts], dtype=bool)
            if bad.any():
                ax.plot(xv[bad], yv[bad], "x", color=line.get_color(), ms=10, mew=2)
        ax.set_xlabel(x + (" (log)" if rep.get("logx") else ""))
        if rep.get("logx"):
            ax.set_xscale("log")
        if not numeric:
            ax.set_xticks(range(len(cats)), cats, rotation=20)
        ax.set_ylabel(f"{label} [{unit}]" if unit else label)
        ax.grid(alpha=0.3)
        if series and len(groups) > 1:
            ax.legend(fontsize=8)
    fig.suptitle(part.title + ("  (x: diverged)" if any(r.get("diverged") is True for r in rows) else ""))
    return f'<img src="data:image/png;base64,{_png(fig)}" alt="{html.escape(part.title)}">'


def boundary_agreement(rows: list[dict[str, Any]]) -> tuple[int, int]:
    """(runs where measured divergence equals 'condition (10) broken', runs)."""
    agree = sum(1 for r in rows if (r.get("diverged") is True) == (r.get("condition_10_holds") is False))
    return agree, len(rows)


def _boundary(part: Part, rows: list[dict[str, Any]]) -> str:
    rep = part.report
    x, y = rep.get("x"), rep.get("y")
    if not (x and y):
        return ""
    fig = Figure(figsize=(6, 4.6))
    ax = fig.subplots()
    X = np.array([_num(_scalar(r.get(x))) for r in rows])
    Y = np.array([_num(_scalar(r.get(y))) for r in rows])
    holds = np.array([r.get("condition_10_holds") is True for r in rows])
    div = np.array([r.get("diverged") is True for r in rows])
    margin = np.array([_num(r.get("condition_10_margin")) for r in rows])
    for mask, marker, label in ((~div, "o", "measured: converged"), (div, "x", "measured: diverged")):
        for ok, color in ((True, "tab:green"), (False, "tab:red")):
            m = mask & (holds == ok)
            if m.any():
                name = f"{label}, (10) {'holds' if ok else 'broken'}"
                ax.scatter(X[m], Y[m], marker=marker, c=color, s=50, label=name)
    if len(rows) >= 3 and np.ptp(X) > 0 and np.ptp(Y) > 0:
        try:
            ax.tricontour(X, Y, margin, levels=[0.0], colors="k", linestyles="--")
            ax.plot([], [], "k--", label="condition (10) boundary: margin = 0")
        except (ValueError, RuntimeError):  # degenerate triangulation
            pass
    agree, total = boundary_agreement(rows)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(f"{part.title}: measured agrees with (10) in {agree}/{total} runs", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return f'<img src="data:image/png;base64,{_png(fig)}" alt="{html.escape(part.title)}">'


def _num(v: Any) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def _cell(v: Any, key: str) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if key in UNITS:
            _, scale, _ = UNITS[key]
            v = v * scale
        return "–" if math.isnan(v) else f"{v:.4g}"
    return html.escape(str(v))


def _table(part: Part, rows: list[dict[str, Any]]) -> str:
    keys = [*part.grid, *part.random]
    metrics = [m for m in TABLE_METRICS if any(m in r for r in rows)]
    heads = [*keys, *metrics]

    def title(k: str) -> str:
        if k == "controller_title":
            return "law"
        return f"{UNITS[k][0]} [{UNITS[k][2]}]" if k in UNITS else k

    out = ["<table><tr>" + "".join(f"<th>{html.escape(title(k))}</th>" for k in ["run", *heads]) + "</tr>"]
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{_cell(r.get(k, ''), k)}</td>" for k in ["run", *heads]) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def write_report(spec: SweepSpec, outcome: SweepOutcome) -> str:
    """Write ``report.html`` into the sweep's folder; returns its path."""
    sections = []
    for part in spec.parts:
        rows = [r for r in outcome.rows if r["part"] == part.name]
        if not rows:
            continue
        kind = part.report.get("kind", "lines")
        figure = _boundary(part, rows) if kind == "boundary" else _lines(part, rows)
        sections.append(
            f"<h2>{html.escape(part.title)}</h2>\n"
            f"<p>{len(rows)} runs; part <code>{html.escape(part.name)}</code>.</p>\n"
            f"{figure}\n<details><summary>table</summary>\n{_table(part, rows)}\n</details>"
        )
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(spec.name)} — pinforce sweep</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}}
table{{border-collapse:collapse;font-size:12px}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}}
img{{max-width:100%}}</style></head><body>
<h1>Sweep {html.escape(spec.name)}</h1>
<p>{html.escape(spec.description)}</p>
<p>Spec <code>{html.escape(spec.path.name)}</code>,
base scenario <code>{html.escape(spec.scenario.name)}</code>,
seed {spec.seed}; {len(outcome.rows)} of {outcome.total} runs, {outcome.wall_time_s:.1f} s wall on
{outcome.executor}{f" ({outcome.workers} workers)" if outcome.executor == "processes" else ""}.
A run counts as diverged if the simulation blew up or its tracking error passed
{spec.divergence_error_m:g} m.</p>
{"".join(sections)}
</body></html>
"""
    path = outcome.out_dir / "report.html"
    write_text(path, page)
    return str(path)
