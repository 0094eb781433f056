"""The calibration document (YAML file, or JSON on stdout): an identified model and its figures, in SI."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.spatial.transform import RigidTransform

from scara_cpa_ros.errors import CalibrationFileError, ModelError
from scara_cpa_ros.files import write_atomically
from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification.adjustment import BASE_COMPONENTS
from scara_cpa_ros.identification.identify import Identification
from scara_cpa_ros.identification.residuals import ErrorFigures
from scara_cpa_ros.model.vector_model import VectorModel, parameter_unit

FORMAT = "scara_cpa_ros/calibration"
FORMAT_VERSION = 1


def _figures(figures: ErrorFigures) -> dict[str, float | int]:
    return {"mean": figures.mean_m, "max": figures.max_m, "rms": figures.rms_m, "count": figures.count}


def calibration_document(
    identification: Identification, source: str, quarantined: Sequence[str] | None = None
) -> dict[str, Any]:
    """The document of msg_docs/calibration_file.md: every length in m, every angle in rad.

    quarantined: why each point set aside was set aside (the identification node's list).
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
        **({"quarantined": list(quarantined)} if quarantined is not None else {}),
    }


def write_calibration(path: Path, document: dict[str, Any], overwrite: bool = False) -> None:
    """Writes the document as YAML, all at once: a failed write leaves no partial file."""
    if path.exists() and not overwrite:
        raise CalibrationFileError(f"{path} exists: choose another --output or pass --force to replace it")
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise CalibrationFileError(f"{directory}: no such directory: create it or choose another --output")
    text = yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=120)
    try:
        write_atomically(path, text)
    except OSError as error:
        raise CalibrationFileError(
            f"{path}: cannot be written ({error.strerror}): free space or choose another path"
        ) from None


def _field(document: dict[str, Any], key: str, path: Path) -> Any:
    if key not in document:
        raise CalibrationFileError(f"{path}: field {key!r} is missing: write the file with scara-cpa identify --output")
    return document[key]


def model_from_document(document: Any, path: Path) -> VectorModel:
    """The identified model of a calibration document; errors name the field at fault."""
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise CalibrationFileError(f"{path}: not a scara_cpa_ros calibration file (format: {FORMAT} is missing)")
    if _field(document, "format_version", path) != FORMAT_VERSION:
        raise CalibrationFileError(
            f"{path}: format_version {document['format_version']!r} is not {FORMAT_VERSION}: "
            "identify again with this version"
        )
    try:
        types = tuple(_field(document, "joint_types", path))
        parameters = {name: float(entry["value"]) for name, entry in _field(document, "parameters", path).items()}
        matrix = np.array(_field(document, "base_in_tracker", path), dtype=float)
    except (TypeError, ValueError, KeyError, AttributeError) as error:
        raise CalibrationFileError(f"{path}: malformed joint_types, parameters or base_in_tracker ({error})") from None
    if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
        raise CalibrationFileError(f"{path}: base_in_tracker must be a 4x4 matrix of numbers")
    rotation = matrix[:3, :3]
    if not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-6) or np.linalg.det(rotation) <= 0:
        raise CalibrationFileError(f"{path}: base_in_tracker's rotation is not orthonormal and right-handed")
    try:
        return VectorModel(types, parameters, RigidTransform.from_matrix(matrix))
    except ModelError as error:
        raise CalibrationFileError(f"{path}: {error}") from None


def read_calibration(path: Path) -> VectorModel:
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CalibrationFileError(
            f"{path}: no such file: give a calibration written by scara-cpa identify --output"
        ) from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        raise CalibrationFileError(
            f"{path}: cannot be read as YAML ({type(error).__name__}): give a calibration file"
        ) from None
    return model_from_document(document, path)
