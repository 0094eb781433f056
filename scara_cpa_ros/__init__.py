"""scara_cpa_ros: SCARA geometric calibration by joint invariants and Circle Point Analysis (Chanal et al. 2021)."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from scara_cpa_ros.data import PointSet, read_points_csv
    from scara_cpa_ros.errors import (
        CalibrationFileError,
        IdentifiabilityError,
        ModelError,
        PointsFileError,
        ScaraCpaError,
        SweepError,
    )
    from scara_cpa_ros.identification import (
        METHODS,
        Identification,
        cpa,
        identify,
        read_calibration,
        write_calibration,
    )
    from scara_cpa_ros.model import PRISMATIC, REVOLUTE, VectorModel, inverse_kinematics

_PUBLIC = {
    "PointSet": "scara_cpa_ros.data",
    "read_points_csv": "scara_cpa_ros.data",
    "CalibrationFileError": "scara_cpa_ros.errors",
    "IdentifiabilityError": "scara_cpa_ros.errors",
    "ModelError": "scara_cpa_ros.errors",
    "PointsFileError": "scara_cpa_ros.errors",
    "ScaraCpaError": "scara_cpa_ros.errors",
    "SweepError": "scara_cpa_ros.errors",
    "METHODS": "scara_cpa_ros.identification",
    "Identification": "scara_cpa_ros.identification",
    "cpa": "scara_cpa_ros.identification",
    "identify": "scara_cpa_ros.identification",
    "read_calibration": "scara_cpa_ros.identification",
    "write_calibration": "scara_cpa_ros.identification",
    "PRISMATIC": "scara_cpa_ros.model",
    "REVOLUTE": "scara_cpa_ros.model",
    "VectorModel": "scara_cpa_ros.model",
    "inverse_kinematics": "scara_cpa_ros.model",
}
__all__ = [
    "METHODS",
    "PRISMATIC",
    "REVOLUTE",
    "CalibrationFileError",
    "IdentifiabilityError",
    "Identification",
    "ModelError",
    "PointSet",
    "PointsFileError",
    "ScaraCpaError",
    "SweepError",
    "VectorModel",
    "cpa",
    "identify",
    "inverse_kinematics",
    "read_calibration",
    "read_points_csv",
    "write_calibration",
]


def __getattr__(name: str) -> Any:
    """The public API, each name imported when first used: a node or a command pays only for what it uses."""
    if name not in _PUBLIC:
        raise AttributeError(f"module 'scara_cpa_ros' has no attribute {name!r}")
    return getattr(importlib.import_module(_PUBLIC[name]), name)
