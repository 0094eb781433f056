"""Text a person reads: identification tables and comparisons, lengths in mm and angles in rad."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from scara_cpa_ros.identification.calibration_document import MonteCarloRecord
from scara_cpa_ros.identification.identify import Identification
from scara_cpa_ros.identification.uncertainty import component_unit
from scara_cpa_ros.model.vector_model import VectorModel, joint_code, parameter_unit
from scara_cpa_ros.units import PARAMETER_DISPLAY


def _value(name: str, value: float | None) -> str:
    if value is None:
        return "-"
    unit, scale = PARAMETER_DISPLAY[parameter_unit(name)]
    return f"{value * scale:.6f}" if unit == "mm" else f"{value * scale:.9f}"


def parameter_table(model: VectorModel, std: Mapping[str, float | None], truth: VectorModel | None = None) -> str:
    """One line per parameter: name, value, unit, std, and the true value when one is known."""
    header = f"{'parameter':<10} {'value':>16} {'unit':<4} {'std':>14}" + (
        f" {'true':>16} {'error/std':>9}" if truth else ""
    )
    lines = [header]
    for name, value in model.parameters.items():
        unit = PARAMETER_DISPLAY[parameter_unit(name)][0]
        line = f"{name:<10} {_value(name, value):>16} {unit:<4} {_value(name, std.get(name)):>14}"
        if truth is not None:
            true_value = truth.parameters[name]
            sigma = std.get(name)
            ratio = f"{(value - true_value) / sigma:+.2f}" if sigma else "fixed"
            line += f" {_value(name, true_value):>16} {ratio:>9}"
        lines.append(line)
    return "\n".join(lines)


def base_frame(model: VectorModel) -> str:
    matrix = model.T_tracker_base.as_matrix()
    rows = ["  [" + "  ".join(f"{v:+.6f}" for v in row[:3]) + f"  {row[3] * 1e3:+12.3f}]" for row in matrix[:3]]
    return "base frame R1 in the tracker frame (T_tracker_base; rotation, translation in mm):\n" + "\n".join(rows)


def identification_report(identification: Identification, source: str, truth: VectorModel | None = None) -> str:
    model = identification.model
    res = identification.residuals
    lines = [
        f"method {identification.method}: a {joint_code(model.joint_types)} robot, {res.overall.count} points"
        f" from {source}",
        parameter_table(model, identification.std, truth),
        base_frame(model),
        f"residuals (mm): mean {res.overall.mean_m * 1e3:.4f}, max {res.overall.max_m * 1e3:.4f}, "
        f"rms {res.overall.rms_m * 1e3:.4f}",
    ]
    for sweep, figures in res.per_sweep.items():
        lines.append(
            f"  sweep {sweep}: mean {figures.mean_m * 1e3:.4f}, max {figures.max_m * 1e3:.4f} ({figures.count} points)"
        )
    for joint, form in identification.forms.items():
        if form.straightness_m is not None:
            lines.append(f"joint {joint} (mm): straightness {form.straightness_m * 1e3:.4f}")
        elif form.flatness_m is not None and form.roundness_m is not None:
            lines.append(
                f"joint {joint} (mm): flatness {form.flatness_m * 1e3:.4f}, roundness {form.roundness_m * 1e3:.4f}"
            )
    if identification.condition_number is not None and identification.sigma_m is not None:
        lines.append(
            f"fit: sigma {identification.sigma_m * 1e3:.4f} mm per coordinate, "
            f"condition number {identification.condition_number:.1f}"
        )
    if identification.time_offset_s is not None:
        std = identification.time_offset_std_s
        lines.append(
            f"time offset (tracker clock minus robot clock): {identification.time_offset_s * 1e3:.4f} ms"
            + ("" if std is None else f", std {std * 1e3:.4f} ms")
        )
    lines += ["how:"] + [f"  - {note}" for note in identification.notes]
    return "\n".join(lines)


def comparison_table(errors: Mapping[str, np.ndarray]) -> str:
    """Table 6 of the paper: max and mean distance between measured and predicted points, mm."""
    lines = [f"{'method':<8} {'max error (mm)':>15} {'mean error (mm)':>16}"]
    for method, distances in errors.items():
        lines.append(f"{method:<8} {distances.max() * 1e3:>15.4f} {distances.mean() * 1e3:>16.4f}")
    return "\n".join(lines)


def monte_carlo_table(record: MonteCarloRecord) -> str:
    """Per free parameter and base component: the Monte Carlo std beside the linearised one (mm, rad, 1)."""
    result, noise = record.result, record.noise
    lines = [
        f"Monte Carlo: {result.runs} re-identifications, tracker noise {noise.constant_m * 1e3:g} mm + "
        f"{noise.per_m * 1e3:g} mm/m (95 %, per coordinate)",
        f"{'parameter':<10} {'unit':<4} {'linearised std':>15} {'Monte Carlo std':>16} {'ratio':>6}",
    ]
    for name in result.names:
        unit, scale = PARAMETER_DISPLAY[component_unit(name)]
        linear, spread = result.linearised_std[name], result.monte_carlo_std[name]
        lines.append(f"{name:<10} {unit:<4} {linear * scale:>15.9f} {spread * scale:>16.9f} {spread / linear:>6.3f}")
    return "\n".join(lines)
