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
from scara_cpa_ros.identification.uncertainty import ParameterCovariance, component_unit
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


def _covariance_field(covariance: ParameterCovariance | None) -> dict[str, Any] | None:
    if covariance is None:
        return None
    return {
        "names": list(covariance.names),
        "units": [component_unit(name) for name in covariance.names],
        "matrix": covariance.matrix.tolist(),
    }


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
        "covariance": _covariance_field(identification.covariance),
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


_COVARIANCE_HINT = "identify again, or remove the field (predictions then have no uncertainty)"


def _covariance(document: dict[str, Any], types: tuple[str, ...], path: Path) -> ParameterCovariance | None:
    """The document's covariance, refused unless it is a symmetric, positive semi-definite SI matrix over
    known names whose diagonal is the square of the stds the document states."""
    field = document.get("covariance")
    if field is None:
        return None
    known = (*parameter_names(types), *BASE_COMPONENTS)
    if not isinstance(field, dict) or set(field) != {"names", "units", "matrix"}:
        raise CalibrationFileError(f"{path}: covariance needs exactly names, units and matrix: {_COVARIANCE_HINT}")
    names, units = field["names"], field["units"]
    if not isinstance(names, list) or not names or any(n not in known for n in names) or len(set(names)) < len(names):
        raise CalibrationFileError(
            f"{path}: covariance.names must list distinct names among {', '.join(known)}: {_COVARIANCE_HINT}"
        )
    if units != [component_unit(n) for n in names]:
        raise CalibrationFileError(
            f"{path}: covariance.units must be the SI unit of each name ({', '.join(component_unit(n) for n in names)})"
        )
    rows = field["matrix"]
    if (
        not isinstance(rows, list)
        or len(rows) != len(names)
        or any(not isinstance(row, list) or len(row) != len(names) for row in rows)
    ):
        raise CalibrationFileError(f"{path}: covariance.matrix must be {len(names)}x{len(names)}, one row per name")
    matrix = np.array(
        [[_number(v, f"covariance.matrix[{i}][{j}]", path) for j, v in enumerate(row)] for i, row in enumerate(rows)]
    )
    scale = np.sqrt(np.abs(np.diag(matrix)))
    if not np.allclose(matrix, matrix.T, rtol=0, atol=1e-9 * float(np.outer(scale, scale).max() or 1.0)):
        raise CalibrationFileError(f"{path}: covariance.matrix is not symmetric: {_COVARIANCE_HINT}")
    unit = np.where(scale > 0, scale, 1.0)
    if np.diag(matrix).min() <= 0 or np.linalg.eigvalsh(matrix / np.outer(unit, unit)).min() < -1e-9:
        raise CalibrationFileError(f"{path}: covariance.matrix is not positive definite: {_COVARIANCE_HINT}")
    stated = _stated_std(document)
    for name, variance in zip(names, np.diag(matrix), strict=True):
        std = stated.get(name)
        if not _is_number(std) or not math.isclose(math.sqrt(variance), std, rel_tol=1e-6):
            raise CalibrationFileError(
                f"{path}: covariance gives {name} a std of {math.sqrt(variance):g}, the document states {std}: "
                "the two come from one identification"
            )
    return ParameterCovariance(tuple(names), matrix)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _stated_std(document: dict[str, Any]) -> dict[str, float | None]:
    """The std the document states for each parameter and base component (None where it states none)."""
    stated: dict[str, float | None] = {}
    for name, entry in (document.get("parameters") or {}).items():
        stated[str(name)] = entry.get("std") if isinstance(entry, dict) else None
    base = document.get("base_in_tracker_std") or {}
    for key, components in (("rotation_rad", BASE_COMPONENTS[:3]), ("translation_m", BASE_COMPONENTS[3:])):
        values = base.get(key) if isinstance(base, dict) else None
        if isinstance(values, list) and len(values) == 3:
            stated.update(zip(components, values, strict=True))
    return stated


def model_from_document(document: Any, path: Path) -> VectorModel:
    """The identified model of a calibration document; errors name the field at fault."""
    return calibration_from_document(document, path)[0]


def calibration_from_document(document: Any, path: Path) -> tuple[VectorModel, ParameterCovariance | None]:
    """The identified model of a calibration document and its covariance (None when it carries none);
    errors name the field at fault."""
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
        model = VectorModel(types, parameters, base)
    except ModelError as error:
        raise CalibrationFileError(f"{path}: {error}") from None
    return model, _covariance(document, types, path)


def no_covariance(path: Path) -> str:
    """What is said of a calibration without a covariance: its predictions come without uncertainties."""
    return (
        f"{path} carries no covariance (its model gives none, or an older version wrote it): no uncertainty "
        "columns; identify with --model vector for them"
    )


def read_calibration(path: Path) -> VectorModel:
    """The identified model of a calibration file (read_calibration_covariance, without the covariance)."""
    return read_calibration_covariance(path)[0]


def read_calibration_covariance(path: Path) -> tuple[VectorModel, ParameterCovariance | None]:
    """The identified model of a calibration file and its covariance, every field checked."""
    document = read_yaml(
        path,
        CalibrationFileError,
        "no such file: give a calibration written by scara-cpa identify --output",
        ": give a calibration file",
    )
    return calibration_from_document(document, path)
