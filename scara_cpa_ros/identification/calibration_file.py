"""The calibration document (YAML file, or JSON on stdout): an identified model and its figures, in SI."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.spatial.transform import RigidTransform

from scara_cpa_ros.errors import CalibrationFileError, ModelError
from scara_cpa_ros.files import read_yaml, write_outputs
from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification.adjustment import BASE_COMPONENTS
from scara_cpa_ros.identification.identify import METHODS, Identification
from scara_cpa_ros.identification.plausibility import plausibility_warnings
from scara_cpa_ros.identification.residuals import ErrorFigures
from scara_cpa_ros.model.vector_model import (
    PRISMATIC,
    REVOLUTE,
    VectorModel,
    joint_code,
    parameter_names,
    parameter_unit,
)
from scara_cpa_ros.units import PARAMETER_LIMITS, PARAMETER_UNITS

FORMAT = "scara_cpa_ros/calibration"
FORMAT_VERSION = 1
MAX_BASE_DISTANCE_M = 200.0
"""Farther than a laser tracker measures."""


def _figures(figures: ErrorFigures) -> dict[str, float | int]:
    return {"mean": figures.mean_m, "max": figures.max_m, "rms": figures.rms_m, "count": figures.count}


def calibration_document(
    identification: Identification,
    source: str,
    quarantined: Sequence[dict[str, Any]] = (),
    notes: Sequence[str] = (),
) -> dict[str, Any]:
    """The document of msg_docs/calibration_file.md: every length in m, every angle in rad.

    quarantined: each point set aside (its `line` or `stamp_ns`, `sweep`, `residual_m`, `reason`);
    notes: what was done to the input before (e.g. repeated lines merged). The document's `warnings`
    are these notes and the plausibility warnings of the identification.
    """
    model = identification.model
    std = identification.std
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "model": identification.method,
        "joint_types": list(model.joint_types),
        "frames": {"tracker": TRACKER_FRAME, "base": BASE_FRAME},
        "parameters": {
            name: {"value": value, "unit": parameter_unit(name), "std": std[name]}
            for name, value in model.parameters.items()
        },
        "base_in_tracker": model.T_tracker_base.as_matrix().tolist(),
        "base_in_tracker_std": {
            "rotation_rad": [std[name] for name in BASE_COMPONENTS[:3]],
            "translation_m": [std[name] for name in BASE_COMPONENTS[3:]],
        },
        "residuals": {
            "overall": _figures(identification.residuals.overall),
            "per_sweep": {str(k): _figures(v) for k, v in identification.residuals.per_sweep.items()},
        },
        "joints": {
            str(joint): {
                "flatness": form.flatness_m,
                "roundness": form.roundness_m,
                "straightness": form.straightness_m,
            }
            for joint, form in identification.forms.items()
        },
        "fit": {
            "points": identification.residuals.overall.count,
            "sigma": identification.sigma_m,
            "condition_number": identification.condition_number,
        },
        "notes": list(identification.notes),
        "source": source,
        "quarantined": list(quarantined),
        "warnings": [*notes, *plausibility_warnings(identification)],
    }


def write_calibration(
    path: Path, document: dict[str, Any], overwrite: bool = False, inputs: Sequence[Path] = ()
) -> None:
    """Writes the document as YAML, all at once: a failed write leaves no partial file; never onto
    one of the inputs, nor onto anything but a regular file (files.write_outputs)."""
    text = yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=120)
    write_outputs([(path, text)], inputs, force=overwrite)


def _field(document: dict[str, Any], key: str, path: Path) -> Any:
    if key not in document:
        raise CalibrationFileError(f"{path}: field {key!r} is missing: write the file with scara-cpa identify --output")
    return document[key]


def _number(value: Any, where: str, path: Path) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CalibrationFileError(f"{path}: {where} is {value!r}, not a finite number: identify again, or correct it")
    return float(value)


def _joint_types(document: dict[str, Any], path: Path) -> tuple[str, ...]:
    types = _field(document, "joint_types", path)
    if not isinstance(types, list) or not types or any(t not in (REVOLUTE, PRISMATIC) for t in types):
        raise CalibrationFileError(f"{path}: joint_types must list revolute or prismatic for each joint")
    if types[0] != REVOLUTE:
        raise CalibrationFileError(f"{path}: joint_types: joint 1 must be revolute (it carries the base frame)")
    return tuple(types)


def _parameters(document: dict[str, Any], types: tuple[str, ...], path: Path) -> dict[str, float]:
    """Every parameter in SI: its value, in the unit it says (converted), finite and of a SCARA's size."""
    entries = _field(document, "parameters", path)
    if not isinstance(entries, dict):
        raise CalibrationFileError(f"{path}: parameters must map each parameter's name to its value, unit and std")
    expected = parameter_names(types)
    missing = [name for name in expected if name not in entries]
    unexpected = [str(name) for name in entries if name not in expected]
    if missing or unexpected:
        raise CalibrationFileError(
            f"{path}: parameters do not fit a {joint_code(types)} robot: missing {', '.join(missing) or 'none'}, "
            f"unexpected {', '.join(unexpected) or 'none'}"
        )
    values = {}
    for name in expected:
        entry = entries[name]
        if not isinstance(entry, dict) or "value" not in entry or "unit" not in entry:
            raise CalibrationFileError(f"{path}: parameters.{name} needs its value and its unit")
        si_unit = parameter_unit(name)
        allowed = PARAMETER_UNITS[si_unit]
        if entry["unit"] not in allowed:
            raise CalibrationFileError(
                f"{path}: parameters.{name} is in {entry['unit']!r}: give it in {' or '.join(allowed)}"
            )
        value = _number(entry["value"], f"parameters.{name}.value", path) * allowed[entry["unit"]]
        if entry.get("std") is not None and _number(entry["std"], f"parameters.{name}.std", path) < 0:
            raise CalibrationFileError(f"{path}: parameters.{name}.std is negative: a standard deviation is not")
        if abs(value) > PARAMETER_LIMITS[si_unit]:
            raise CalibrationFileError(
                f"{path}: parameters.{name} is {value:g} {si_unit}, more than a SCARA has "
                f"({PARAMETER_LIMITS[si_unit]:g} {si_unit}): check its value and unit"
            )
        values[name] = value
    return values


def _base(document: dict[str, Any], path: Path) -> RigidTransform:
    try:
        matrix = np.array(_field(document, "base_in_tracker", path), dtype=float)
    except (TypeError, ValueError):
        matrix = np.zeros(0)
    if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
        raise CalibrationFileError(f"{path}: base_in_tracker must be a 4x4 matrix of finite numbers")
    if not np.array_equal(matrix[3], [0.0, 0.0, 0.0, 1.0]):
        raise CalibrationFileError(
            f"{path}: base_in_tracker's last row is {matrix[3].tolist()}, not [0, 0, 0, 1]: it is not a rigid transform"
        )
    rotation = matrix[:3, :3]
    if not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-6) or np.linalg.det(rotation) <= 0:
        raise CalibrationFileError(f"{path}: base_in_tracker's rotation is not orthonormal and right-handed")
    distance = float(np.linalg.norm(matrix[:3, 3]))
    if distance > MAX_BASE_DISTANCE_M:
        raise CalibrationFileError(
            f"{path}: base_in_tracker puts the robot {distance:g} m from the tracker, beyond a tracker's range "
            f"({MAX_BASE_DISTANCE_M:g} m): its translation is in m"
        )
    return RigidTransform.from_matrix(matrix)


def model_from_document(document: Any, path: Path) -> VectorModel:
    """The identified model of a calibration document; errors name the field at fault."""
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise CalibrationFileError(f"{path}: not a scara_cpa_ros calibration file (format: {FORMAT} is missing)")
    version = _field(document, "format_version", path)
    if isinstance(version, bool) or version != FORMAT_VERSION:
        raise CalibrationFileError(
            f"{path}: format_version {version!r} is not {FORMAT_VERSION}: identify again with this version"
        )
    if document.get("model") not in METHODS:
        raise CalibrationFileError(
            f"{path}: model {document.get('model')!r} is not one of {', '.join(METHODS)}: identify again"
        )
    types = _joint_types(document, path)
    parameters = _parameters(document, types, path)
    base = _base(document, path)
    try:
        return VectorModel(types, parameters, base)
    except ModelError as error:
        raise CalibrationFileError(f"{path}: {error}") from None


def read_calibration(path: Path) -> VectorModel:
    document = read_yaml(
        path,
        CalibrationFileError,
        "no such file: give a calibration written by scara-cpa identify --output",
        ": give a calibration file",
    )
    return model_from_document(document, path)
