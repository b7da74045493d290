"""The sweep's report: one HTML page, a figure and a table per part, and the agreement with condition (10)."""

from __future__ import annotations

import base64
import math
import re
from pathlib import Path

from helpers import PAPER
from pinforce.study.outcome import SweepOutcome
from pinforce.study.report import boundary_agreement, write_report
from pinforce.study.spec import load_spec

SPEC = f"""
name = "report"
description = "a <test> & its report"
scenario = "{PAPER.as_posix()}"
[[part]]
name = "lines"
title = "Laws against the stiffness"
[part.grid]
"controller.type" = ["robust", "impedance"]
"environment.delta_Ke" = [0.0, 300.0]
[part.report]
x = "environment.delta_Ke"
series = "controller.type"
metrics = ["rms_error_m", "peak_torque_nm"]
[[part]]
name = "categories"
[part.grid]
"controller.type" = ["robust", "impedance"]
[[part]]
name = "boundary"
[part.grid]
"environment.delta_Ke" = [100.0, 250.0]
"controller.Kp" = [250.0, 300.0]
[part.report]
kind = "boundary"
x = "environment.delta_Ke"
y = "controller.Kp"
[[part]]
name = "unrun"
[part.grid]
"controller.K" = [0.0, 10.0]
"""


def _row(run: int, part: str, diverged: bool, holds: bool | None, **values) -> dict:
    margin = None if holds is None else (10.0 if holds else -10.0)
    return {
        "run": run,
        "part": part,
        **values,
        "status": "completed",
        "diverged": diverged,
        "rms_error_m": 0.0123 + 0.001 * run,
        "max_error_m": 0.02,
        "rms_force_error_n": math.nan,
        "peak_torque_nm": 50.0 + run,
        "time_saturated": 0.25,
        "chattering_nm_per_s": 10.0,
        "condition_10_holds": holds,
        "condition_10_margin": margin,
    }


def test_boundary_agreement_counts_runs_where_divergence_matches_a_broken_condition_10() -> None:
    rows = [
        _row(0, "b", diverged=True, holds=False),  # agrees
        _row(1, "b", diverged=False, holds=True),  # agrees
        _row(2, "b", diverged=True, holds=True),  # (10) holds, yet it diverged
        _row(3, "b", diverged=False, holds=False),  # (10) broken, yet it converged
        _row(4, "b", diverged=False, holds=None),  # no condition (10): counted as not broken
        _row(5, "b", diverged=True, holds=None),
    ]
    assert boundary_agreement(rows) == (3, 6)
    assert boundary_agreement([]) == (0, 0)


def _outcome(tmp_path: Path) -> tuple[str, str]:
    path = tmp_path / "spec.toml"
    path.write_text(SPEC)
    spec = load_spec(path)
    rows = [
        _row(0, "lines", False, True, **{"controller.type": "robust", "environment.delta_Ke": 0.0}),
        _row(1, "lines", True, False, **{"controller.type": "robust", "environment.delta_Ke": 300.0}),
        _row(2, "lines", False, None, **{"controller.type": "impedance", "environment.delta_Ke": 0.0}),
        _row(3, "lines", False, None, **{"controller.type": "impedance", "environment.delta_Ke": 300.0}),
        _row(4, "categories", False, True, **{"controller.type": "robust"}),
        _row(5, "categories", False, None, **{"controller.type": "impedance"}),
    ]
    for i, (dKe, Kp) in enumerate([(100.0, 250.0), (100.0, 300.0), (250.0, 250.0), (250.0, 300.0)]):
        broken = Kp - 100.0 - dKe <= 0.0
        rows.append(
            _row(6 + i, "boundary", broken, not broken, **{"environment.delta_Ke": dKe, "controller.Kp": Kp})
        )
    outcome = SweepOutcome(rows, total=12, wall_time_s=1.5, executor="processes", workers=2, out_dir=tmp_path)
    report = write_report(spec, outcome)
    return report, Path(report).read_text()


def test_the_report_has_a_section_a_figure_and_a_table_per_part_with_runs(tmp_path: Path) -> None:
    report, page = _outcome(tmp_path)
    assert report == str(tmp_path / "report.html")
    assert page.startswith("<!DOCTYPE html>") and "<title>report — pinforce sweep</title>" in page
    assert "a &lt;test&gt; &amp; its report" in page  # escaped
    assert "10 of 12 runs, 1.5 s wall on\nprocesses (2 workers)" in page
    titles = re.findall(r"<h2>(.*?)</h2>", page)
    assert titles == ["Laws against the stiffness", "categories", "boundary"]  # "unrun" has no rows
    images = re.findall(r'<img src="data:image/png;base64,([^"]+)" alt="([^"]+)">', page)
    assert [alt for _, alt in images] == titles
    for data, _ in images:
        png = base64.b64decode(data)
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5_000
    assert page.count("<table>") == 3 and "<p>4 runs; part <code>lines</code>.</p>" in page


def test_the_tables_cells(tmp_path: Path) -> None:
    _, page = _outcome(tmp_path)
    lines = page[page.index("<h2>Laws against the stiffness</h2>") : page.index("<h2>categories</h2>")]
    heads = re.findall(r"<th>(.*?)</th>", lines)
    assert heads[:3] == ["run", "controller.type", "environment.delta_Ke"]
    assert (
        "rms tracking error [mm]" in heads
        and "time saturated [%]" in heads
        and "condition_10_margin" in heads
    )
    first = re.findall(r"<tr>(.*?)</tr>", lines)[1]
    cells = re.findall(r"<td>(.*?)</td>", first)
    row = dict(zip(heads, cells, strict=True))
    assert row["run"] == "0" and row["controller.type"] == "robust" and row["diverged"] == "no"
    # In the units shown: 0.0123 m is 12.3 mm, a share of 0.25 is 25 %.
    assert row["rms tracking error [mm]"] == "12.3" and row["time saturated [%]"] == "25"
    assert row["rms force error [N]"] == "–"  # NaN: no surface force target
    third = re.findall(r"<tr>(.*?)</tr>", lines)[3]
    impedance = dict(zip(heads, re.findall(r"<td>(.*?)</td>", third), strict=True))
    assert impedance["controller.type"] == "impedance"
    assert impedance["condition_10_margin"] in ("", "–"), (
        f"a law without condition (10) shows {impedance['condition_10_margin']!r} as its margin; "
        "its cell should be empty, as in runs.csv"
    )
