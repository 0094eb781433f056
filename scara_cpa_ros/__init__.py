"""scara_cpa_ros: SCARA geometric calibration by joint invariants and Circle Point Analysis (Chanal et al. 2021)."""

from scara_cpa_ros.data import PointSet, read_points_csv
from scara_cpa_ros.errors import (
    CalibrationFileError,
    IdentifiabilityError,
    ModelError,
    PointsFileError,
    ScaraCpaError,
    SweepError,
)
from scara_cpa_ros.identification import METHODS, Identification, cpa, identify, read_calibration, write_calibration
from scara_cpa_ros.model import PRISMATIC, REVOLUTE, VectorModel, inverse_kinematics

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
