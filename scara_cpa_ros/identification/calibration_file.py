"""The calibration file: the calibration document as YAML, written whole and read with every field checked."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import yaml

from scara_cpa_ros.errors import CalibrationFileError
from scara_cpa_ros.files import CALIBRATION_OUTPUT, read_yaml, write_outputs
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.model.vector_model import VectorModel


def calibration_yaml(document: CalibrationDocument) -> str:
    """The document as the text of a calibration file."""
    return yaml.safe_dump(document.encode(), sort_keys=False, default_flow_style=None, width=120)


def write_calibration(
    path: Path, document: CalibrationDocument, overwrite: bool = False, inputs: Sequence[Path] = ()
) -> None:
    """Writes the document as YAML, all at once: a failed write leaves no partial file; never onto
    one of the inputs, nor onto anything but a regular file (files.write_outputs)."""
    write_outputs([(path, calibration_yaml(document))], inputs, force=overwrite, kind=CALIBRATION_OUTPUT)


def read_calibration_document(path: Path) -> CalibrationDocument:
    """The calibration document of a file, every field checked (decode_calibration)."""
    document = read_yaml(
        path,
        CalibrationFileError,
        "no such file: give a calibration written by scara-cpa identify --output",
        ": give a calibration file",
    )
    return decode_calibration(document, str(path))


def read_calibration(path: Path) -> VectorModel:
    """The identified model of a calibration file."""
    return read_calibration_document(path).model


def no_covariance(path: Path) -> str:
    """What is said of a calibration without a covariance: its predictions come without uncertainties."""
    return (
        f"{path} carries no covariance (its model gives none, or an older version wrote it): no uncertainty "
        "columns; identify with --method vector for them"
    )
