"""A robot's history as one HTML page, in the campaign report's style: its calibrations, each parameter over
time with its 95 % interval, how far the predicted target moved between calibrations, and the drift checks."""

from __future__ import annotations

import datetime

import numpy as np

from scara_cpa_ros.registry.history import History
from scara_cpa_ros.report.figures import history_figure, png
from scara_cpa_ros.report.page import Z_95, fixed, image, page, table
from scara_cpa_ros.units import PARAMETER_DISPLAY


def _moment(ns: int) -> datetime.datetime:
    return datetime.datetime.fromtimestamp(ns / 1e9, datetime.UTC)


def _when(ns: int) -> str:
    return _moment(ns).strftime("%Y-%m-%d %H:%M:%S UTC")


def history_page(history: History) -> str:
    entries = history.entries
    rows = []
    for e in entries:
        c, change = e.calibration, e.position_change
        moved = "-" if change is None else f"{change.largest_m * 1e3:.4f}"
        u = "-" if change is None or change.u_m is None else f"{change.u_m * 1e3:.4f}"
        rows.append([f"#{c.id}", _when(c.date_ns), c.campaign_id or "(from a CSV)", c.method, c.points,
                     fixed(None if c.sigma_m is None else c.sigma_m * 1e3, 4), moved, u])  # fmt: skip
    sections = [
        "<h2>Calibrations</h2>",
        table(
            [
                "calibration",
                "date",
                "campaign",
                "method",
                "points",
                "sigma (mm)",
                "largest move of the target since the previous (mm)",
                "its u (mm, k = 1)",
            ],
            rows,
        ),
    ]
    checks = [(_moment(c.checked_ns), c.changed) for c in history.drift_checks]
    if history.drift_checks:
        sections.append("<h2>Drift checks</h2>")
        sections.append(table(
            ["check", "date", "against", "poses", "chi-square", "threshold", "largest deviation (mm)", "verdict"],
            [[f"#{c.id}", _when(c.checked_ns), f"#{c.calibration_id}", c.poses, f"{c.statistic:.1f}",
              f"{c.threshold:.1f}", f"{c.largest_deviation_m * 1e3:.4f}", "changed" if c.changed else "unchanged"]
             for c in history.drift_checks],
        ))  # fmt: skip
    sections.append("<h2>Parameters</h2>")
    change_rows = []
    dates = [_moment(e.calibration.date_ns) for e in entries]
    for k, step in enumerate(entries[0].parameters if entries else ()):
        unit, scale = PARAMETER_DISPLAY[step.unit]
        values = np.array([e.parameters[k].value for e in entries]) * scale
        stds = np.array([e.parameters[k].std or 0.0 for e in entries]) * scale
        if not stds.any() and np.ptp(values) == 0:
            continue  # fixed by convention in every calibration
        sections.append(image(png(history_figure(step.name, unit, dates, values, Z_95 * stds, checks)), step.name))
        for e in entries[1:]:
            p = e.parameters[k]
            if p.change is not None:
                significance = "-" if p.significance is None else f"{p.significance:.1f}"
                change_std = "-" if p.change_std is None else f"{p.change_std * scale:.6g}"
                change_rows.append([step.name, f"#{e.calibration.id}", f"{p.change * scale:+.6g}", change_std,
                                    significance, unit])  # fmt: skip
    if change_rows:
        sections.append("<h2>Changes from the previous calibration</h2>")
        sections.append('<p class="note">significance: the change over the root of the two stds squared; beyond 3 '
                        "the robot moved more than its calibrations can tell.</p>")  # fmt: skip
        sections.append(table(["parameter", "calibration", "change", "its std", "significance", "unit"], change_rows))
    return page(f"Calibration history: {history.serial}", "Made by scara-cpa history from the registry", sections)
