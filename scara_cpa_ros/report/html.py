"""A campaign's report as one self-contained HTML page: its tables, and its figures embedded as PNG."""

from __future__ import annotations

import time
from html import escape
from pathlib import Path

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.identify import METHODS, identify
from scara_cpa_ros.identification.quarantine import identify_robustly
from scara_cpa_ros.identification.time_offset import moving_sweeps
from scara_cpa_ros.identification.tracker_residuals import BASE_COMPONENTS
from scara_cpa_ros.model.vector_model import VectorModel, joint_code, parameter_unit
from scara_cpa_ros.report.error_map import error_maps
from scara_cpa_ros.report.figures import (
    attained_figure,
    direction_figure,
    error_map_figure,
    joint_figure,
    png,
    residual_figure,
    stabilisation_figure,
    validation_figure,
)
from scara_cpa_ros.report.page import Z_95, fixed, image, page, table
from scara_cpa_ros.report.sources import ReportSources, read_sources
from scara_cpa_ros.robot import robot_for_joints
from scara_cpa_ros.units import PARAMETER_DISPLAY, describe_joint_value
from scara_cpa_ros.verification.document import VerificationDocument
from scara_cpa_ros.verification.evaluation import attained_in_base
from scara_cpa_ros.verification.procedure import REPORTED


def _campaign(src: ReportSources, robot_name: str, used: int) -> str:
    plan, aside = src.campaign.plan, src.calibration.quarantined
    sweeps = []
    for sweep in sorted(set(int(k) for k in plan.sweep)):
        values = plan.q[plan.sweep == sweep, sweep - 1]
        kind = plan.joint_types[sweep - 1]
        low, high = (describe_joint_value(v, kind) for v in (values.min(), values.max()))
        sweeps.append(f"sweep {sweep}: {int((plan.sweep == sweep).sum())} stops, {low} to {high}")
    for number, continuous in enumerate(plan.continuous, start=1):
        kind = plan.joint_types[continuous.joint - 1]
        low, high, speed = (describe_joint_value(v, kind) for v in (continuous.low, continuous.high, continuous.speed))
        sweeps.append(f"continuous sweep {number}: joint {continuous.joint}, {low} to {high} and back at {speed}/s")
    recorded = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime(src.start_ns / 1e9)) if src.start_ns else "-"
    rows: list[list[object]] = [
        ["robot", f"{robot_name} ({joint_code(plan.joint_types)})"],
        ["plan", f"{len(plan)} stops; " + "; ".join(sweeps)],
        ["campaign id", src.campaign.campaign_id or "-"],
        ["recorded", recorded],
        ["tracker", src.tracker or "-"],
        ["method", src.calibration.method],
        ["points used", used],
        ["points set aside", len(aside)],
    ]
    offset = src.calibration.time_offset
    if offset is not None:
        std = "" if offset.std_s is None else f" (std {offset.std_s * 1e3:.4f} ms)"
        rows.append(["tracker clock offset", f"{offset.value_s * 1e3:.4f} ms{std}, tracker clock minus robot clock"])
    out = "<h2>Campaign</h2>" + table(["", ""], rows)
    if aside:
        out += "<p>Set aside:</p>" + table(
            ["point (stamp ns or line)", "sweep", "residual (mm)", "why"],
            [[a.stamp_ns if a.line is None else a.line, a.sweep,
              fixed(None if a.residual_m is None else a.residual_m * 1e3, 4), a.reason] for a in aside],
        )  # fmt: skip
    for reason in src.campaign.set_aside:
        out += f'<p class="note">reading or pose set aside: {escape(reason)}</p>'
    return out


def _parameters(src: ReportSources) -> str:
    calibration = src.calibration
    rows = []
    for name, value_si in calibration.model.parameters.items():
        unit, scale = PARAMETER_DISPLAY[parameter_unit(name)]
        value, std = value_si * scale, calibration.std.get(name)
        digits = 6 if unit == "mm" else 9
        if std is None:
            interval = "-"
        elif std == 0:
            interval = "fixed (gauge)"
        else:
            low, high = value - Z_95 * std * scale, value + Z_95 * std * scale
            interval = f"[{low:.{digits}f}, {high:.{digits}f}]"
        rows.append([name, f"{value:.{digits}f}", unit, fixed(None if std is None else std * scale, digits), interval])
    matrix = calibration.model.T_tracker_base.as_matrix()
    base_rows = [[f"{v:+.9f}" for v in row[:3]] + [f"{row[3] * 1e3:+.4f}"] for row in matrix[:3]]
    base_std = [calibration.std.get(name) for name in BASE_COMPONENTS]
    fit = calibration.fit
    out = "<h2>Parameters</h2>" + table(["parameter", "value", "unit", "std", "95 % interval"], rows)
    out += "<p>Base frame <code>scara_base</code> in the tracker frame (T_tracker_base: rotation, translation mm):</p>"
    out += table(["r1", "r2", "r3", "t (mm)"], base_rows)
    if any(v is not None for v in base_std):
        rotation = ", ".join("-" if v is None else f"{v:.3e}" for v in base_std[:3])
        translation = ", ".join("-" if v is None else f"{v * 1e3:.4f}" for v in base_std[3:])
        out += f'<p class="note">std of the base frame: rotation {rotation} rad, translation {translation} mm</p>'
    condition = None if fit is None else fit.condition_number
    sigma = None if fit is None or fit.sigma_m is None else fit.sigma_m * 1e3
    out += (f"<p>Condition number of the adjustment: {fixed(condition, 1)}; sigma "
            f"{fixed(sigma, 4)} mm per coordinate.</p>")  # fmt: skip
    return out


def _validation(src: ReportSources, kept_points: PointSet) -> str:
    """Figure 11 and Table 6 of the paper, on the pose test's nominal readings (joints commanded, target read)."""
    paired = [(q, src.readings[stamp]) for stamp, q in src.nominal_poses if stamp in src.readings]
    if not paired:
        return ('<h2>Validation</h2><p class="note">No validation points: this campaign ran no pose test '
                "(its nominal pass gives them).</p>")  # fmt: skip
    q = np.array([p[0] for p in paired])
    p_tracker = np.array([p[1] for p in paired])
    errors = {}
    for method in METHODS:
        model = src.calibration.model if method == src.calibration.method else identify(kept_points, method).model
        errors[method] = np.linalg.norm(model.target_in_tracker(q) - p_tracker, axis=1)
    rows = [[m, f"{e.max() * 1e3:.4f}", f"{e.mean() * 1e3:.4f}"] for m, e in errors.items()]
    return (
        "<h2>Validation</h2>"
        f"<p>{len(q)} validation points: the readings of the pose test's nominal pass at the joints commanded, "
        "none of them used by the identification.</p>"
        + image(png(validation_figure(errors)), "Prediction errors per validation point (Figure 11)")
        + "<p>Method comparison (the paper's Table 6), every method identified on the campaign's points:</p>"
        + table(["method", "max error (mm)", "mean error (mm)"], rows)
    )


def _stabilisation_curves(
    src: ReportSources, verification: VerificationDocument, nominal: VectorModel
) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    dims = 2 if verification.planar else 3
    attained = {(e.name, r): figures.attained_base_m for e in verification.positions for r in REPORTED.values()
                if (figures := e.figures(r)) is not None}  # fmt: skip
    curves: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {"before": [], "after": []}
    for a in verification.approaches:
        if not 1 <= a.cycle <= verification.stream_cycles:
            continue
        window = (src.stream_ns >= a.command_stamp_ns) & (src.stream_ns < a.reading_stamp_ns)
        if not window.any():
            continue
        p_base = attained_in_base(src.calibration.model, nominal, src.stream_p[window])
        rest = np.array(attained[(a.position, REPORTED[a.pass_name])][a.cycle - 1])
        distance = np.linalg.norm(p_base[:, :dims] - rest[:dims], axis=1)
        t_s = (src.stream_ns[window] - a.command_stamp_ns) / 1e9 * verification.time_scale
        curves[REPORTED[a.pass_name]].append((t_s, distance))
    return curves


_ISO_COLUMNS = [
    ("ap_mm", "AP (mm)", 4),
    ("rp_mm", "RP (mm)", 4),
    ("overshoot_mm", "overshoot (mm)", 4),
    ("stabilization_time_s", "stabilisation time (s)", 3),
    ("height_error_mm", "height error (mm)", 4),
]
"""The pose test's figures: the document's field, its heading, its digits (height error: in the plane only)."""


def _iso_table(verification: VerificationDocument) -> str:
    """One row per position; each figure before and after under its heading, so that it fits a page."""
    columns = _ISO_COLUMNS if verification.planar else _ISO_COLUMNS[:-1]
    head = "<tr><th rowspan=\"2\">position</th><th rowspan=\"2\">commanded (mm)</th>" + "".join(
        f'<th colspan="2" title="{key}">{escape(heading)}</th>' for key, heading, _ in columns
    ) + "</tr><tr>" + "".join(
        f'<th title="{key} {r}">{r}</th>' for key, _, _ in columns for r in ("before", "after")
    ) + "</tr>"  # fmt: skip
    body = ""
    for entry in verification.positions:
        commanded = ", ".join(f"{v * 1e3:.1f}" for v in entry.commanded_base_m)
        cells = [fixed(None if (f := entry.figures(r)) is None else getattr(f, key), digits)
                 for key, _, digits in columns for r in ("before", "after")]  # fmt: skip
        body += "<tr>" + "".join(f"<td>{escape(c)}</td>" for c in [entry.name, commanded, *cells]) + "</tr>"
    return f'<table class="iso"><thead>{head}</thead><tbody>{body}</tbody></table>'


def _iso9283(src: ReportSources, nominal: VectorModel) -> str:
    verification = src.verification
    if verification is None:
        return '<h2>ISO 9283 pose test</h2><p class="note">This campaign ran no pose test (--no-verify).</p>'
    plane = "in the base plane (x, y)" if verification.planar else "in x, y, z"
    curves = _stabilisation_curves(src, verification, nominal)
    out = (
        f"<h2>ISO 9283 pose test</h2><p>{escape(verification.standard)}: {verification.cycles} cycles P1-P5, "
        f"AP and RP {plane}; before: commanded with the nominal geometry; after: through the compensator. "
        f"Overshoot and stabilisation time (band {verification.band_mm:g} mm) over the first "
        f"{verification.stream_cycles} cycles, from the tracker's continuous mode.</p>"
        + _iso_table(verification)
        + image(png(attained_figure(verification)), "Attained positions, before and after")
    )
    if curves["before"] or curves["after"]:
        caption = "Approaches recorded by the tracker's continuous mode: distance to the attained position"
        out += image(png(stabilisation_figure(curves, verification.band_mm)), caption)
    return out


def campaign_report(bag: Path, robot_path: Path | None = None) -> str:
    """The report of the campaign recorded in `bag`, as HTML text."""
    src = read_sources(bag)
    model = src.calibration.model
    robot, _ = robot_for_joints(model.joint_types, robot_path, f"the calibration of {bag}")
    points = src.campaign.points
    outcome = identify_robustly(points, src.calibration.method)
    fitted = outcome.identification
    aside_rows = {q.row for q in outcome.quarantined}
    kept = points.select(~np.isin(points.rows, list(aside_rows)))
    sections = [_campaign(src, robot.name, len(kept)), _parameters(src), "<h2>Joints</h2>"]
    for joint, entry in src.calibration.forms.items():
        named = (
            ("flatness", entry.flatness_m),
            ("roundness", entry.roundness_m),
            ("straightness", entry.straightness_m),
        )
        form = ", ".join(f"{k} {v * 1e3:.4f} mm" for k, v in named if v is not None)
        sections.append(f"<p>joint {joint}: {escape(form)}</p>")
    if fitted is not None:
        for sweep in fitted.sweeps.values():
            sections.append(image(png(joint_figure(sweep)), f"Joint {sweep.joint}: fitted features"))
        # A continuous campaign's joints at each reading's instant: its stamp less the clock offset.
        offset = src.calibration.time_offset
        taken = kept.at_time_offset(offset.value_s) if offset is not None else kept
        direction = taken.directions
        reached = taken.q if direction is None else model.approached(taken.q, direction, taken.travel)
        distances = np.linalg.norm(model.target_in_tracker(reached) - kept.p_tracker, axis=1)
        maps = error_maps(model, src.calibration.covariance, taken)
        if maps:
            sections.append("<h2>Joint errors beyond geometry</h2>")
            caption = "Each joint's error map: its readings' angular residuals and the identified curve, out and back"
            sections.append(image(png(error_map_figure(maps)), caption))
        sections.append("<h2>Residuals</h2>")
        sections.append(image(png(residual_figure(distances, kept.sweep)), "Residuals per point"))
        if moving_sweeps(kept):
            caption = "Residuals against the joint, out and back (continuous sweeps)"
            sections.append(image(png(direction_figure(taken, distances)), caption))
    else:
        sections.append(f'<p class="note">The points give no fit here: {escape(str(outcome.failure))}</p>')
    sections.append(table(["sweep", "points", "mean (mm)", "max (mm)", "rms (mm)"],
                           [[k, v.count, f"{v.mean_m * 1e3:.4f}", f"{v.max_m * 1e3:.4f}", f"{v.rms_m * 1e3:.4f}"]
                            for k, v in src.calibration.per_sweep.items()]))  # fmt: skip
    sections.append(_validation(src, kept))
    sections.append(_iso9283(src, robot.nominal_model()))
    title = f"Calibration report: {bag.name}"
    return page(title, f"Made by scara-cpa report from {bag}", sections)
