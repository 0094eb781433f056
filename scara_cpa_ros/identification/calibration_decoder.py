"""The calibration document's decoder (msg_docs/calibration_file.md): every field checked, refused in one line."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.spatial.transform import RigidTransform

from scara_cpa_ros.errors import CalibrationFileError, ModelError
from scara_cpa_ros.fields import Fields
from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification.calibration_document import (
    FORMAT,
    READABLE_VERSIONS,
    TIME_UNITS,
    CalibrationDocument,
    FitFigures,
    MonteCarloRecord,
    QuarantinedPoint,
    TimeOffset,
)
from scara_cpa_ros.identification.identify import METHODS
from scara_cpa_ros.identification.monte_carlo import MonteCarlo, TrackerMpe
from scara_cpa_ros.identification.residuals import ErrorFigures, JointForm
from scara_cpa_ros.identification.time_offset import MAX_TIME_OFFSET_S
from scara_cpa_ros.identification.tracker_residuals import BASE_COMPONENTS
from scara_cpa_ros.identification.uncertainty import ParameterCovariance, component_unit
from scara_cpa_ros.model.vector_model import (
    PRISMATIC,
    REVOLUTE,
    VectorModel,
    is_joint_error_name,
    joint_code,
    joint_error_joint,
    parameter_names,
    parameter_unit,
)
from scara_cpa_ros.robot.scara_size import base_problem, geometry_problem
from scara_cpa_ros.units import PARAMETER_UNITS

_HINT = "identify again, or correct it"
_MISSING = "write the file with scara-cpa identify --output"
_COVARIANCE_HINT = "identify again, or remove the field (predictions then have no uncertainty)"


def decode_calibration(document: Any, where: str) -> CalibrationDocument:
    """The document read from YAML or JSON (`where` names the file or topic); a CalibrationFileError names
    the field at fault. Lengths in mm and angles in deg are converted; the descriptive fields
    (residuals, joints, fit, notes, source, quarantined, warnings, monte_carlo) may be absent."""
    fields = Fields(document, where, CalibrationFileError, _HINT)
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise CalibrationFileError(f"{where}: not a scara_cpa_ros calibration file (format: {FORMAT} is missing)")
    version = fields.required("format_version", _MISSING)
    if isinstance(version, bool) or version not in READABLE_VERSIONS:
        raise CalibrationFileError(
            f"{where}: format_version {version!r} is not one this reads "
            f"({', '.join(map(str, READABLE_VERSIONS))}): identify again with this version"
        )
    key = "method" if version >= 3 else "model"  # its name until version 2
    method = document.get(key)
    if method not in METHODS:
        raise CalibrationFileError(f"{where}: {key} {method!r} is not one of {', '.join(METHODS)}: identify again")
    _check_frames(fields)
    types = _joint_types(fields)
    parameters, std = _parameters(fields, types, joint_errors=version >= 2)
    std.update(_base_std(fields))
    try:
        model = VectorModel(types, parameters, _base(fields))
    except ModelError as error:
        raise CalibrationFileError(f"{where}: {error}") from None
    overall, per_sweep = _residuals(fields)
    return CalibrationDocument(
        str(method),
        model,
        std,
        _covariance(fields, types, std, tuple(n for n in parameters if is_joint_error_name(n))),
        overall,
        per_sweep,
        _forms(fields),
        _fit(fields),
        fields.texts("notes"),
        fields.text("source"),
        _quarantined(fields),
        fields.texts("warnings"),
        _monte_carlo(fields),
        _time_offset(fields),
        fields.text("campaign_id") or None,
    )


def _check_frames(fields: Fields) -> None:
    """The frames the document says it is in, if it says: ours (laser_tracker, scara_base), or refused. Every
    reader (predict, compensate, correct-joints, urdf, the registry) takes its points and base there: a
    calibration in other frames would be read in them and the URDF written with ours."""
    frames = fields.document.get("frames")
    if frames is None:
        return
    frames = fields.mapping(frames, "frames")
    for key, ours in (("tracker", TRACKER_FRAME), ("base", BASE_FRAME)):
        if frames.get(key, ours) != ours:
            raise fields.refuse(
                f"frames.{key} is {frames.get(key)!r}: this version's calibrations are in {ours} (frames.tracker "
                f"{TRACKER_FRAME}, frames.base {BASE_FRAME}): identify again from points in them"
            )


def _joint_types(fields: Fields) -> tuple[str, ...]:
    types = fields.required("joint_types", _MISSING)
    if not isinstance(types, list) or not types or any(t not in (REVOLUTE, PRISMATIC) for t in types):
        raise fields.refuse("joint_types must list revolute or prismatic for each joint")
    if types[0] != REVOLUTE:
        raise fields.refuse("joint_types: joint 1 must be revolute (it carries the base frame)")
    return tuple(types)


def _parameters(fields: Fields, types: tuple[str, ...], joint_errors: bool
                ) -> tuple[dict[str, float], dict[str, float | None]]:  # fmt: skip
    """Every parameter in SI and its std: in the unit it says (converted), finite and of a SCARA's size; a
    version-2 document's transmission-error coefficients too, of its revolute joints."""
    entries = fields.required("parameters", _MISSING)
    if not isinstance(entries, dict):
        raise fields.refuse("parameters must map each parameter's name to its value, unit and std")
    revolute = {k for k, kind in enumerate(types, start=1) if kind == REVOLUTE}
    terms = [n for n in entries if joint_errors and isinstance(n, str) and joint_error_joint(n) in revolute]
    expected = (*parameter_names(types), *terms)
    missing = [name for name in expected if name not in entries]
    unexpected = [str(name) for name in entries if name not in expected]
    if missing or unexpected:
        raise fields.refuse(
            f"parameters do not fit a {joint_code(types)} robot: missing {', '.join(missing) or 'none'}, "
            f"unexpected {', '.join(unexpected) or 'none'}"
        )
    values: dict[str, float] = {}
    std: dict[str, float | None] = {}
    for name in expected:
        entry = entries[name]
        if not isinstance(entry, dict) or "value" not in entry or "unit" not in entry:
            raise fields.refuse(f"parameters.{name} needs its value and its unit")
        si_unit = parameter_unit(name)
        allowed = PARAMETER_UNITS[si_unit]
        if entry["unit"] not in allowed:
            raise fields.refuse(f"parameters.{name} is in {entry['unit']!r}: give it in {' or '.join(allowed)}")
        value = fields.number(entry["value"], f"parameters.{name}.value") * allowed[entry["unit"]]
        deviation = fields.optional_number(entry.get("std"), f"parameters.{name}.std")
        if deviation is not None and deviation < 0:
            raise fields.refuse(f"parameters.{name}.std is negative: a standard deviation is not")
        values[name] = value
        std[name] = deviation  # SI whatever the value's unit: the covariance's diagonal, as identify writes it
    problem = geometry_problem(values, types)
    if problem:
        raise fields.refuse(f"parameters: {problem}")
    return values, std


def _base(fields: Fields) -> RigidTransform:
    try:
        matrix = np.array(fields.required("base_in_tracker", _MISSING), dtype=float)
    except (TypeError, ValueError):
        matrix = np.zeros(0)
    if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
        raise fields.refuse("base_in_tracker must be a 4x4 matrix of finite numbers")
    if not np.array_equal(matrix[3], [0.0, 0.0, 0.0, 1.0]):
        raise fields.refuse(
            f"base_in_tracker's last row is {matrix[3].tolist()}, not [0, 0, 0, 1]: it is not a rigid transform"
        )
    rotation = matrix[:3, :3]
    if not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-6) or np.linalg.det(rotation) <= 0:
        raise fields.refuse("base_in_tracker's rotation is not orthonormal and right-handed")
    problem = base_problem(matrix[:3, 3].tolist())
    if problem:
        raise fields.refuse(f"base_in_tracker: {problem}")
    return RigidTransform.from_matrix(matrix)


def _base_std(fields: Fields) -> dict[str, float | None]:
    """The std of the base components, from base_in_tracker_std (None where it gives none)."""
    stated: dict[str, float | None] = dict.fromkeys(BASE_COMPONENTS)
    field = fields.document.get("base_in_tracker_std")
    if field is None:
        return stated
    field = fields.mapping(field, "base_in_tracker_std")
    for key, components in (("rotation_rad", BASE_COMPONENTS[:3]), ("translation_m", BASE_COMPONENTS[3:])):
        values = field.get(key)
        if values is None:
            continue
        if not isinstance(values, list) or len(values) != 3:
            raise fields.refuse(f"base_in_tracker_std.{key} must be 3 numbers (or null)")
        for name, value in zip(components, values, strict=True):
            deviation = fields.optional_number(value, f"base_in_tracker_std.{key}")
            if deviation is not None and deviation < 0:
                raise fields.refuse(f"base_in_tracker_std.{key} is negative: a standard deviation is not")
            stated[name] = deviation
    return stated


def _covariance(
    fields: Fields, types: tuple[str, ...], stated: Mapping[str, float | None], terms: tuple[str, ...] = ()
) -> ParameterCovariance | None:
    """The covariance, refused unless it is a symmetric, positive definite SI matrix over known names whose
    diagonal is the square of the stds the document states."""
    field = fields.document.get("covariance")
    if field is None:
        return None
    known = (*parameter_names(types), *BASE_COMPONENTS, *terms)
    if not isinstance(field, dict) or set(field) != {"names", "units", "matrix"}:
        raise fields.refuse(f"covariance needs exactly names, units and matrix: {_COVARIANCE_HINT}")
    names, units = field["names"], field["units"]
    if not isinstance(names, list) or not names or any(n not in known for n in names) or len(set(names)) < len(names):
        raise fields.refuse(f"covariance.names must list distinct names among {', '.join(known)}: {_COVARIANCE_HINT}")
    if units != [component_unit(n) for n in names]:
        raise fields.refuse(
            f"covariance.units must be the SI unit of each name ({', '.join(component_unit(n) for n in names)})"
        )
    rows = field["matrix"]
    if (
        not isinstance(rows, list)
        or len(rows) != len(names)
        or any(not isinstance(row, list) or len(row) != len(names) for row in rows)
    ):
        raise fields.refuse(f"covariance.matrix must be {len(names)}x{len(names)}, one row per name")
    matrix = np.array(
        [[fields.number(v, f"covariance.matrix[{i}][{j}]") for j, v in enumerate(row)] for i, row in enumerate(rows)]
    )
    scale = np.sqrt(np.abs(np.diag(matrix)))
    if not np.allclose(matrix, matrix.T, rtol=0, atol=1e-9 * float(np.outer(scale, scale).max() or 1.0)):
        raise fields.refuse(f"covariance.matrix is not symmetric: {_COVARIANCE_HINT}")
    unit = np.where(scale > 0, scale, 1.0)
    if np.diag(matrix).min() <= 0 or np.linalg.eigvalsh(matrix / np.outer(unit, unit)).min() < -1e-9:
        raise fields.refuse(f"covariance.matrix is not positive definite: {_COVARIANCE_HINT}")
    for name, variance in zip(names, np.diag(matrix), strict=True):
        std = stated.get(name)
        if std is None or not math.isclose(math.sqrt(variance), std, rel_tol=1e-6):
            raise fields.refuse(
                f"covariance gives {name} a std of {math.sqrt(variance):g}, the document states {std}: "
                "the two come from one identification"
            )
    return ParameterCovariance(tuple(names), matrix)


def _figures(fields: Fields, value: Any, field: str) -> ErrorFigures:
    entry = fields.mapping(value, field)
    mean, largest, rms = (fields.number(entry.get(k), f"{field}.{k}") for k in ("mean", "max", "rms"))
    return ErrorFigures(mean, largest, rms, fields.count(entry.get("count"), f"{field}.count"))


def _residuals(fields: Fields) -> tuple[ErrorFigures | None, dict[int, ErrorFigures]]:
    field = fields.document.get("residuals")
    if field is None:
        return None, {}
    field = fields.mapping(field, "residuals")
    overall = field.get("overall")
    per_sweep = fields.mapping(field.get("per_sweep") or {}, "residuals.per_sweep")
    return (
        None if overall is None else _figures(fields, overall, "residuals.overall"),
        {
            fields.joint_key(k, "residuals.per_sweep"): _figures(fields, v, f"residuals.per_sweep.{k}")
            for k, v in per_sweep.items()
        },
    )


def _forms(fields: Fields) -> dict[int, JointForm]:
    forms = {}
    for key, value in fields.mapping(fields.document.get("joints") or {}, "joints").items():
        entry = fields.mapping(value, f"joints.{key}")
        flatness, roundness, straightness = (
            fields.optional_number(entry.get(k), f"joints.{key}.{k}") for k in ("flatness", "roundness", "straightness")
        )
        forms[fields.joint_key(key, "joints")] = JointForm(flatness, roundness, straightness)
    return forms


def _fit(fields: Fields) -> FitFigures | None:
    field = fields.document.get("fit")
    if field is None:
        return None
    field = fields.mapping(field, "fit")
    return FitFigures(
        fields.count(field.get("points"), "fit.points"),
        fields.optional_number(field.get("sigma"), "fit.sigma"),
        fields.optional_number(field.get("condition_number"), "fit.condition_number"),
    )


def _quarantined(fields: Fields) -> tuple[QuarantinedPoint, ...]:
    entries = fields.document.get("quarantined") or []
    if not isinstance(entries, list):
        raise fields.refuse("quarantined is not a list: identify again, or correct it")
    points = []
    for k, value in enumerate(entries, start=1):
        entry = fields.mapping(value, f"quarantined[{k}]")
        line, stamp = entry.get("line"), entry.get("stamp_ns")
        reason = entry.get("reason")
        if (line is None) == (stamp is None) or not isinstance(reason, str):
            raise fields.refuse(f"quarantined[{k}] needs a line or a stamp_ns, and a reason")
        points.append(
            QuarantinedPoint(
                None if line is None else fields.count(line, f"quarantined[{k}].line"),
                None if stamp is None else fields.count(stamp, f"quarantined[{k}].stamp_ns"),
                fields.count(entry.get("sweep"), f"quarantined[{k}].sweep"),
                fields.optional_number(entry.get("residual_m"), f"quarantined[{k}].residual_m"),
                reason,
            )
        )
    return tuple(points)


def _monte_carlo(fields: Fields) -> MonteCarloRecord | None:
    field = fields.document.get("monte_carlo")
    if field is None:
        return None
    field = fields.mapping(field, "monte_carlo")
    noise = fields.mapping(field.get("noise"), "monte_carlo.noise")
    std = fields.mapping(field.get("std"), "monte_carlo.std")
    spread: dict[str, float] = {}
    linearised: dict[str, float] = {}
    for name, value in std.items():
        entry = fields.mapping(value, f"monte_carlo.std.{name}")
        spread[str(name)] = fields.number(entry.get("monte_carlo"), f"monte_carlo.std.{name}.monte_carlo")
        linearised[str(name)] = fields.number(entry.get("linearised"), f"monte_carlo.std.{name}.linearised")
    result = MonteCarlo(fields.count(field.get("runs"), "monte_carlo.runs"), tuple(spread), spread, linearised)
    mpe = TrackerMpe(
        fields.number(noise.get("mpe_m"), "monte_carlo.noise.mpe_m"),
        fields.number(noise.get("mpe_per_m"), "monte_carlo.noise.mpe_per_m"),
    )
    return MonteCarloRecord(result, mpe, fields.count(field.get("seed"), "monte_carlo.seed"))


def _time_offset(fields: Fields) -> TimeOffset | None:
    field = fields.document.get("time_offset")
    if field is None:
        return None
    field = fields.mapping(field, "time_offset")
    unit = field.get("unit")
    if unit not in TIME_UNITS:
        raise fields.refuse(f"time_offset.unit is {unit!r}: give s (or ms)")
    value = fields.number(field.get("value"), "time_offset.value") * TIME_UNITS[unit]
    if abs(value) > MAX_TIME_OFFSET_S:
        raise fields.refuse(
            f"time_offset.value is {value:g} s, more than clocks of one cell differ ({MAX_TIME_OFFSET_S:g} s): "
            "check its unit"
        )
    std = fields.optional_number(field.get("std"), "time_offset.std")
    if std is not None and std < 0:
        raise fields.refuse(f"time_offset.std is {std:g}, negative: identify again, or correct it")
    return TimeOffset(value, None if std is None else std * TIME_UNITS[unit])
