"""The report's figures, drawn with matplotlib (Agg) and kept as PNG bytes: mm and degrees, as a person reads them."""

from __future__ import annotations

import datetime
import io
from typing import TYPE_CHECKING

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.sweeps import RevoluteSweep, Sweep
from scara_cpa_ros.identification.time_offset import moving_sweeps
from scara_cpa_ros.model.vector_model import REVOLUTE
from scara_cpa_ros.report.error_map import ErrorMap
from scara_cpa_ros.verification.document import VerificationDocument

if TYPE_CHECKING:
    from matplotlib.figure import Figure

MAX_BARS = 500
"""The residuals of at most this many points are drawn as bars."""
_PASS_STYLE = {"before": ("tab:red", "before (nominal commands)"), "after": ("tab:blue", "after (compensated)")}


def png(figure: Figure) -> bytes:
    """The figure as PNG (96 dpi), drawn by Agg (no display, no pyplot state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    buffer = io.BytesIO()
    FigureCanvasAgg(figure).print_png(buffer, metadata={"Software": None})
    return buffer.getvalue()


def _figure(width: float, height: float) -> Figure:
    # Imported when a figure is drawn: matplotlib takes half a second, which every other command would pay.
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def joint_figure(sweep: Sweep) -> Figure:
    """A revolute sweep: its points in the plane of its circle with the circle, their distance to the plane
    (normal residual) and to the circle (radial residual) against the joint value, as the paper's Figures
    8-10; a prismatic sweep: the points' distance to the line against the joint value."""
    q = sweep.points.q[:, sweep.joint - 1]
    if not isinstance(sweep, RevoluteSweep):
        figure = _figure(6, 3)
        axis = figure.subplots()
        axis.plot(q * 1e3, sweep.line.deviations * 1e3, "o")
        axis.set(xlabel=f"joint {sweep.joint} (mm)", ylabel="distance to the line (mm)",
                 title=f"joint {sweep.joint}: straightness {sweep.line.straightness * 1e3:.4f} mm")  # fmt: skip
        axis.grid(alpha=0.3)
        return figure
    circle, plane = sweep.circle, sweep.plane
    figure = _figure(13, 3.8)
    shape, normal, radial = figure.subplots(1, 3)
    angles = np.linspace(-np.pi, np.pi, 361)
    shape.plot(circle.radius * 1e3 * np.cos(angles), circle.radius * 1e3 * np.sin(angles), "-", color="0.6",
               label="fitted circle")  # fmt: skip
    r = (circle.radius + circle.radial_deviations) * 1e3
    shape.plot(r * np.cos(circle.azimuths), r * np.sin(circle.azimuths), "o", ms=4, label="points (projected)")
    shape.set(aspect="equal", xlabel="u (mm)", ylabel="v (mm)",
              title=f"joint {sweep.joint}: circle of radius {circle.radius * 1e3:.3f} mm")  # fmt: skip
    shape.legend(loc="lower left", fontsize=8)
    degrees = np.rad2deg(q)
    normal.axhline(0.0, color="0.6")
    normal.plot(degrees, plane.distances * 1e3, "o", ms=4)
    normal.set(xlabel=f"joint {sweep.joint} (deg)", ylabel="distance to the plane (mm)",
               title=f"normal residuals: flatness {plane.flatness * 1e3:.4f} mm")  # fmt: skip
    radial.axhline(0.0, color="0.6")
    radial.plot(degrees, circle.radial_deviations * 1e3, "o", ms=4, color="tab:orange")
    radial.set(xlabel=f"joint {sweep.joint} (deg)", ylabel="radial deviation (mm)",
               title=f"radial residuals: roundness {circle.roundness * 1e3:.4f} mm")  # fmt: skip
    for axis in (normal, radial):
        axis.grid(alpha=0.3)
    return figure


def residual_figure(distances_m: np.ndarray, sweep: np.ndarray) -> Figure:
    """Distance between each measured point and the model's prediction, by point, coloured by sweep."""
    figure = _figure(10, 3.2)
    axis = figure.subplots()
    index = np.arange(1, len(distances_m) + 1)
    for k in np.unique(sweep):
        rows = sweep == k
        if len(index) <= MAX_BARS:
            axis.bar(index[rows], distances_m[rows] * 1e3, label=f"sweep {k}")
        else:  # a continuous campaign's thousands: one polyline of stems split by NaN (a bar each took 30 s,
            # a collection of a line each 0.7 s)
            count = int(rows.sum())
            x = np.repeat(index[rows], 3).astype(float)
            y = np.column_stack([np.zeros(count), distances_m[rows] * 1e3, np.full(count, np.nan)])
            axis.plot(x, y.ravel(), "-", color=f"C{k - 1}", lw=0.5, label=f"sweep {k}")
    axis.set(xlabel="point (in the order measured)", ylabel="residual (mm)", title="residuals of the calibration")
    axis.legend(fontsize=8, loc="upper right")  # "best" searches every bar
    axis.grid(alpha=0.3, axis="y")
    return figure


def direction_figure(points: PointSet, distances_m: np.ndarray) -> Figure:
    """A continuous campaign's residuals against the moving joint's value (at each reading's instant), out and
    back apart, one panel per continuous sweep: a clock offset left in the points shows as two bands."""
    moving = moving_sweeps(points)
    figure = _figure(6 * len(moving), 3.4)
    axes = figure.subplots(1, len(moving), squeeze=False)[0]
    assert points.dq is not None
    for axis, k in zip(axes, moving, strict=True):
        rows = points.sweep == k
        revolute = points.joint_types[k - 1] == REVOLUTE
        value = np.rad2deg(points.q[:, k - 1]) if revolute else points.q[:, k - 1] * 1e3
        for sign, colour, label in ((1.0, "tab:blue", "out (joint value rising)"), (-1.0, "tab:red", "back")):
            way = rows & (np.sign(points.dq[:, k - 1]) == sign)
            axis.plot(value[way], distances_m[way] * 1e3, ".", ms=2, color=colour, label=f"{label}: {int(way.sum())}")
        axis.set(xlabel=f"joint {k} ({'deg' if revolute else 'mm'})", ylabel="residual (mm)",
                 title=f"continuous sweep of joint {k}")  # fmt: skip
        axis.legend(fontsize=8, markerscale=4, loc="upper right")  # "best" searches thousands of points
        axis.grid(alpha=0.3)
    return figure


MAX_DOTS = 4000
"""The readings of each direction drawn at most in an error map (evenly taken): more only blacken it."""


def error_map_figure(maps: list[ErrorMap]) -> Figure:
    """Each joint's error beyond geometry against its angle (urad, deg): its readings' angular residuals, out and
    back apart, under the identified curve each way with its 95 % band."""
    figure = _figure(6 * len(maps), 3.6)
    axes = figure.subplots(1, len(maps), squeeze=False)[0]
    for axis, m in zip(axes, maps, strict=True):
        for sign, colour, label in ((1.0, "tab:blue", "out"), (-1.0, "tab:red", "back")):
            way = np.flatnonzero(m.direction == sign)
            way = way[np.argsort(m.q[way])]
            if not len(way):
                continue
            degrees = np.rad2deg(m.q[way])
            shown = way[np.linspace(0, len(way) - 1, min(len(way), MAX_DOTS)).astype(int)]
            axis.plot(np.rad2deg(m.q[shown]), m.residual[shown] * 1e6, ".", ms=1.5, alpha=0.4, color=colour,
                      label=f"{label}: {len(way)} readings")  # fmt: skip
            curve, band = m.curve[way] * 1e6, m.band[way] * 1e6
            axis.plot(degrees, curve, "-", color=colour, lw=1.2)
            axis.fill_between(degrees, curve - band, curve + band, color=colour, alpha=0.25, lw=0)
        lost = f"lost motion {m.lost_motion * 1e6:.1f} +/- {m.lost_motion_std * 1e6:.1f} urad"
        if m.take_up:
            lost += f",\ntaken up over {m.take_up * 1e3:.2f} +/- {m.take_up_std * 1e3:.2f} mrad after a reversal"
        axis.set(xlabel=f"joint {m.joint} (deg)", ylabel="angular error (urad)",
                 title=f"joint {m.joint}: identified error, 95 % band; {lost}")  # fmt: skip
        axis.legend(fontsize=8, markerscale=6, loc="upper right")
        axis.grid(alpha=0.3)
    return figure


def validation_figure(errors_m: dict[str, np.ndarray]) -> Figure:
    """Prediction errors at the validation points of each model, as the paper's Figure 11."""
    figure = _figure(10, 3.2)
    axis = figure.subplots()
    for method, errors in errors_m.items():
        axis.plot(np.arange(1, len(errors) + 1), errors * 1e3, "o-", ms=3, label=method)
    axis.set(xlabel="validation point", ylabel="|measured - predicted| (mm)",
             title="prediction errors at the validation points")  # fmt: skip
    axis.legend(fontsize=8)
    axis.grid(alpha=0.3)
    return figure


def attained_figure(verification: VerificationDocument) -> Figure:
    """Each position's attained positions about the commanded one (origin), before and after, one scale."""
    positions = verification.positions
    figure = _figure(3.0 * len(positions), 3.4)
    axes = figure.subplots(1, len(positions), sharex=True, sharey=True, squeeze=False)[0]
    for axis, entry in zip(axes, positions, strict=True):
        commanded = np.array(entry.commanded_base_m)
        for reported, (colour, label) in _PASS_STYLE.items():
            figures = entry.figures(reported)
            if figures is None:
                continue
            attained = (np.array(figures.attained_base_m) - commanded) * 1e3
            axis.plot(attained[:, 0], attained[:, 1], "o", ms=3, color=colour, label=label)
        axis.plot(0, 0, "k+", ms=12)
        axis.set(title=entry.name, xlabel="x - commanded (mm)", aspect="equal")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("y - commanded (mm)")
    axes[0].legend(fontsize=7, loc="best")
    figure.suptitle("attained positions about the commanded one (+), base frame")
    return figure


def stabilisation_figure(curves: dict[str, list[tuple[np.ndarray, np.ndarray]]], band_mm: float) -> Figure:
    """Distance to the attained position against time during each recorded approach, before and after."""
    figure = _figure(12, 3.6)
    axes = figure.subplots(1, 2, sharey=True)
    for axis, (reported, (colour, label)) in zip(axes, _PASS_STYLE.items(), strict=True):
        for t_s, distance_m in curves.get(reported, []):
            axis.plot(t_s, distance_m * 1e3, color=colour, alpha=0.5, lw=0.8)
        axis.axhline(band_mm, color="k", ls="--", lw=0.8, label=f"band {band_mm:g} mm")
        axis.set(yscale="log", xlabel="time since the command (s)", title=label)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    axes[0].set_ylabel("distance to the attained position (mm)")
    return figure


def history_figure(name: str, unit: str, dates: list[datetime.datetime], values: np.ndarray,
                   half_widths: np.ndarray, checks: list[tuple[datetime.datetime, bool]]) -> Figure:  # fmt: skip
    """One parameter over a robot's calibrations, each with its 95 % interval (display units); the drift checks
    as vertical lines (red: the robot had changed)."""
    from matplotlib.dates import date2num

    figure = _figure(10, 2.6)
    axis = figure.subplots()
    axis.errorbar(date2num(dates), values, yerr=half_widths, fmt="o-", ms=4, capsize=3)
    for moment, changed in checks:
        axis.axvline(float(date2num(moment)), color="tab:red" if changed else "tab:green", alpha=0.5, lw=1)
    axis.xaxis_date()
    axis.set(ylabel=f"{name} ({unit})", title=f"{name} over the calibrations (drift checks: green unchanged, red "
             "changed)")  # fmt: skip
    axis.grid(alpha=0.3)
    figure.autofmt_xdate()
    return figure
