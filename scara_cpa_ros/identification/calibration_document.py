"""The calibration document (msg_docs/calibration_file.md): one typed structure, its encoder and its decoder."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import RigidTransform

from scara_cpa_ros.errors import CalibrationFileError, ModelError
from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification.identify import METHODS, Identification
from scara_cpa_ros.identification.monte_carlo import MonteCarlo, TrackerMpe
from scara_cpa_ros.identification.plausibility import plausibility_warnings
from scara_cpa_ros.identification.quarantine import Quarantined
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

FORMAT = "scara_cpa_ros/calibration"
FORMAT_VERSION = 2
"""The latest: a calibration may carry each revolute joint's errors beyond geometry among its parameters
(transmission error `te<k>c<m>`, `te<k>s<m>`; lost motion `lm<k>`). One without writes version 1, which
every earlier reader reads."""
READABLE_VERSIONS = (1, 2)
MONTE_CARLO_CONFIDENCE = 0.95
"""The share of a coordinate's errors the tracker's MPE bounds (its std is the MPE / 1.96)."""
_COVARIANCE_HINT = "identify again, or remove the field (predictions then have no uncertainty)"


@dataclass(frozen=True)
class QuarantinedPoint:
    """A point set aside before the fit, named by its CSV line or by its reading's stamp."""

    line: int | None
    stamp_ns: int | None
    sweep: int
    residual_m: float | None
    """Its distance to the vector model fitted with it; None when a sweep check named it."""
    reason: str

    @classmethod
    def of(cls, quarantined: Quarantined, stamps: Sequence[int] | None = None) -> QuarantinedPoint:
        """A point the robust fit quarantined, named by its CSV line, or by its stamp where the points are
        tied readings (stamps[row - 1])."""
        stamp = None if stamps is None else stamps[quarantined.row - 1]
        line = quarantined.row if stamps is None else None
        return cls(line, stamp, quarantined.sweep, quarantined.residual_m, quarantined.reason)

    @property
    def where(self) -> str:
        return f"line {self.line}" if self.line is not None else f"the point stamped {self.stamp_ns} ns"


@dataclass(frozen=True)
class MonteCarloRecord:
    """What `identify --monte-carlo` found, with the noise model and seed it used."""

    result: MonteCarlo
    noise: TrackerMpe
    seed: int


@dataclass(frozen=True)
class TimeOffset:
    """A continuous campaign's clock offset: the tracker's clock minus the robot's, s."""

    value_s: float
    std_s: float | None
    """None where the method gives none (cpa, dh1, dh2 take it from the sweeps' phases)."""


TIME_UNITS = {"s": 1.0, "ms": 1e-3}


@dataclass(frozen=True)
class FitFigures:
    points: int
    sigma_m: float | None
    """A-posteriori std of one coordinate."""
    condition_number: float | None


@dataclass(frozen=True)
class CalibrationDocument:
    """An identified model with its uncertainty and figures, SI: what a calibration file holds."""

    method: str
    """vector, cpa, dh1 or dh2."""
    model: VectorModel
    std: Mapping[str, float | None]
    """Per model parameter and base component (BASE_COMPONENTS): its std; 0 where fixed, None where none."""
    covariance: ParameterCovariance | None
    overall: ErrorFigures | None
    """Residuals of every point; None in a document that does not give them."""
    per_sweep: Mapping[int, ErrorFigures]
    forms: Mapping[int, JointForm]
    fit: FitFigures | None
    notes: tuple[str, ...]
    source: str
    quarantined: tuple[QuarantinedPoint, ...]
    warnings: tuple[str, ...]
    monte_carlo: MonteCarloRecord | None = None
    time_offset: TimeOffset | None = None
    """For a continuous campaign's calibration; None (the field absent) for a stopped robot's."""
    campaign_id: str | None = None
    """The campaign the points are of (its plan's campaign_id), live or from its bag; None (the field absent)
    for a points file's: what `registry add --bag` checks the bag against."""

    @classmethod
    def of(
        cls,
        identification: Identification,
        source: str,
        quarantined: Sequence[QuarantinedPoint] = (),
        notes: Sequence[str] = (),
        campaign_id: str | None = None,
    ) -> CalibrationDocument:
        """The document of an identification; `notes` say what was done to the input before (e.g. repeated
        lines merged) and come first among its warnings, then the identification's plausibility warnings."""
        residuals = identification.residuals
        offset = identification.time_offset_s
        return cls(
            identification.method,
            identification.model,
            dict(identification.std),
            identification.covariance,
            residuals.overall,
            dict(residuals.per_sweep),
            dict(identification.forms),
            FitFigures(residuals.overall.count, identification.sigma_m, identification.condition_number),
            tuple(identification.notes),
            source,
            tuple(quarantined),
            (*notes, *plausibility_warnings(identification)),
            time_offset=None if offset is None else TimeOffset(offset, identification.time_offset_std_s),
            campaign_id=campaign_id,
        )

    def with_monte_carlo(self, record: MonteCarloRecord) -> CalibrationDocument:
        return dataclasses.replace(self, monte_carlo=record)

    @property
    def points(self) -> int | None:
        """The points the fit used, when the document says."""
        return None if self.fit is None else self.fit.points

    # --- the encoder ----------------------------------------------------------------------
    def encode(self) -> dict[str, Any]:
        """The document as YAML or JSON holds it: every length in m, every angle in rad."""
        model, std = self.model, self.std
        document: dict[str, Any] = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION if any(map(is_joint_error_name, model.parameters)) else 1,
            "model": self.method,
            "joint_types": list(model.joint_types),
            "frames": {"tracker": TRACKER_FRAME, "base": BASE_FRAME},
            "parameters": {
                name: {"value": value, "unit": parameter_unit(name), "std": std.get(name)}
                for name, value in model.parameters.items()
            },
            "base_in_tracker": model.T_tracker_base.as_matrix().tolist(),
            "base_in_tracker_std": {
                "rotation_rad": [std.get(name) for name in BASE_COMPONENTS[:3]],
                "translation_m": [std.get(name) for name in BASE_COMPONENTS[3:]],
            },
            "covariance": None if self.covariance is None else _encode_covariance(self.covariance),
            "residuals": {
                "overall": None if self.overall is None else _encode_figures(self.overall),
                "per_sweep": {str(k): _encode_figures(v) for k, v in self.per_sweep.items()},
            },
            "joints": {
                str(joint): {
                    "flatness": form.flatness_m,
                    "roundness": form.roundness_m,
                    "straightness": form.straightness_m,
                }
                for joint, form in self.forms.items()
            },
            "fit": None
            if self.fit is None
            else {"points": self.fit.points, "sigma": self.fit.sigma_m, "condition_number": self.fit.condition_number},
            "notes": list(self.notes),
            "source": self.source,
            "quarantined": [_encode_quarantined(q) for q in self.quarantined],
            "warnings": list(self.warnings),
        }
        if self.monte_carlo is not None:
            document["monte_carlo"] = _encode_monte_carlo(self.monte_carlo)
        if self.time_offset is not None:
            document["time_offset"] = {"value": self.time_offset.value_s, "std": self.time_offset.std_s, "unit": "s"}
        if self.campaign_id is not None:
            document["campaign_id"] = self.campaign_id
        return document

    # --- the decoder ----------------------------------------------------------------------
    @classmethod
    def decode(cls, document: Any, path: Path) -> CalibrationDocument:
        """The document read from YAML or JSON at `path` (a file, or a topic); a CalibrationFileError names
        the field at fault. Lengths in mm and angles in deg are converted; the descriptive fields
        (residuals, joints, fit, notes, source, quarantined, warnings, monte_carlo) may be absent."""
        fields = _Fields(document, path)
        if not isinstance(document, dict) or document.get("format") != FORMAT:
            raise CalibrationFileError(f"{path}: not a scara_cpa_ros calibration file (format: {FORMAT} is missing)")
        version = fields.required("format_version")
        if isinstance(version, bool) or version not in READABLE_VERSIONS:
            raise CalibrationFileError(
                f"{path}: format_version {version!r} is not one this reads (1, {FORMAT_VERSION}): identify again "
                "with this version"
            )
        method = document.get("model")
        if method not in METHODS:
            raise CalibrationFileError(f"{path}: model {method!r} is not one of {', '.join(METHODS)}: identify again")
        _check_frames(fields)
        types = _joint_types(fields)
        parameters, std = _parameters(fields, types, joint_errors=version >= 2)
        std.update(_base_std(fields))
        try:
            model = VectorModel(types, parameters, _base(fields))
        except ModelError as error:
            raise CalibrationFileError(f"{path}: {error}") from None
        overall, per_sweep = _residuals(fields)
        return cls(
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


def _encode_figures(figures: ErrorFigures) -> dict[str, float | int]:
    return {"mean": figures.mean_m, "max": figures.max_m, "rms": figures.rms_m, "count": figures.count}


def _encode_covariance(covariance: ParameterCovariance) -> dict[str, Any]:
    return {
        "names": list(covariance.names),
        "units": [component_unit(name) for name in covariance.names],
        "matrix": covariance.matrix.tolist(),
    }


def _encode_quarantined(point: QuarantinedPoint) -> dict[str, Any]:
    where = {"line": point.line} if point.line is not None else {"stamp_ns": point.stamp_ns}
    return {**where, "sweep": point.sweep, "residual_m": point.residual_m, "reason": point.reason}


def _encode_monte_carlo(record: MonteCarloRecord) -> dict[str, Any]:
    result, noise = record.result, record.noise
    return {
        "runs": result.runs,
        "seed": record.seed,
        "noise": {"mpe_m": noise.constant_m, "mpe_per_m": noise.per_m, "confidence": MONTE_CARLO_CONFIDENCE},
        "std": {
            name: {"monte_carlo": result.monte_carlo_std[name], "linearised": result.linearised_std[name]}
            for name in result.names
        },
    }


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


class _Fields:
    """The raw document's fields, each read as its type or refused in one line that names it."""

    def __init__(self, document: Any, path: Path) -> None:
        self.document = document if isinstance(document, dict) else {}
        self.path = path

    def refuse(self, what: str) -> CalibrationFileError:
        return CalibrationFileError(f"{self.path}: {what}")

    def required(self, key: str) -> Any:
        if key not in self.document:
            raise self.refuse(f"field {key!r} is missing: write the file with scara-cpa identify --output")
        return self.document[key]

    def number(self, value: Any, where: str) -> float:
        if not _is_number(value):
            raise self.refuse(f"{where} is {value!r}, not a finite number: identify again, or correct it")
        return float(value)

    def optional_number(self, value: Any, where: str) -> float | None:
        return None if value is None else self.number(value, where)

    def count(self, value: Any, where: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise self.refuse(f"{where} is {value!r}, not a count: identify again, or correct it")
        return value

    def mapping(self, value: Any, where: str) -> dict[Any, Any]:
        if not isinstance(value, dict):
            raise self.refuse(f"{where} is not a mapping: identify again, or correct it")
        return value

    def text(self, key: str) -> str:
        value = self.document.get(key, "")
        if not isinstance(value, str):
            raise self.refuse(f"{key} is not text: identify again, or correct it")
        return value

    def texts(self, key: str) -> tuple[str, ...]:
        value = self.document.get(key) or []
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.refuse(f"{key} is not a list of text: identify again, or correct it")
        return tuple(value)

    def joint_key(self, key: Any, where: str) -> int:
        if not str(key).isdigit() or int(str(key)) < 1:
            raise self.refuse(f"{where} names {key!r}, not a joint number: identify again, or correct it")
        return int(str(key))


def _check_frames(fields: _Fields) -> None:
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


def _joint_types(fields: _Fields) -> tuple[str, ...]:
    types = fields.required("joint_types")
    if not isinstance(types, list) or not types or any(t not in (REVOLUTE, PRISMATIC) for t in types):
        raise fields.refuse("joint_types must list revolute or prismatic for each joint")
    if types[0] != REVOLUTE:
        raise fields.refuse("joint_types: joint 1 must be revolute (it carries the base frame)")
    return tuple(types)


def _parameters(fields: _Fields, types: tuple[str, ...], joint_errors: bool
                ) -> tuple[dict[str, float], dict[str, float | None]]:  # fmt: skip
    """Every parameter in SI and its std: in the unit it says (converted), finite and of a SCARA's size; a
    version-2 document's transmission-error coefficients too, of its revolute joints."""
    entries = fields.required("parameters")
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


def _base(fields: _Fields) -> RigidTransform:
    try:
        matrix = np.array(fields.required("base_in_tracker"), dtype=float)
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


def _base_std(fields: _Fields) -> dict[str, float | None]:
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
    fields: _Fields, types: tuple[str, ...], stated: Mapping[str, float | None], terms: tuple[str, ...] = ()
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


def _figures(fields: _Fields, value: Any, where: str) -> ErrorFigures:
    entry = fields.mapping(value, where)
    mean, largest, rms = (fields.number(entry.get(k), f"{where}.{k}") for k in ("mean", "max", "rms"))
    return ErrorFigures(mean, largest, rms, fields.count(entry.get("count"), f"{where}.count"))


def _residuals(fields: _Fields) -> tuple[ErrorFigures | None, dict[int, ErrorFigures]]:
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


def _forms(fields: _Fields) -> dict[int, JointForm]:
    forms = {}
    for key, value in fields.mapping(fields.document.get("joints") or {}, "joints").items():
        entry = fields.mapping(value, f"joints.{key}")
        flatness, roundness, straightness = (
            fields.optional_number(entry.get(k), f"joints.{key}.{k}") for k in ("flatness", "roundness", "straightness")
        )
        forms[fields.joint_key(key, "joints")] = JointForm(flatness, roundness, straightness)
    return forms


def _fit(fields: _Fields) -> FitFigures | None:
    field = fields.document.get("fit")
    if field is None:
        return None
    field = fields.mapping(field, "fit")
    return FitFigures(
        fields.count(field.get("points"), "fit.points"),
        fields.optional_number(field.get("sigma"), "fit.sigma"),
        fields.optional_number(field.get("condition_number"), "fit.condition_number"),
    )


def _quarantined(fields: _Fields) -> tuple[QuarantinedPoint, ...]:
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


def _monte_carlo(fields: _Fields) -> MonteCarloRecord | None:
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


def _time_offset(fields: _Fields) -> TimeOffset | None:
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
