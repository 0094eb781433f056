"""Data the package reads and writes: points, points CSV files, calibration files."""

from scara_cpa_ros.data.calibration_file import (
    calibration_document,
    model_from_document,
    read_calibration,
    write_calibration,
)
from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.data.points_csv import read_joints_csv, read_points_csv, write_points_csv

__all__ = [
    "PointSet",
    "calibration_document",
    "model_from_document",
    "read_calibration",
    "read_joints_csv",
    "read_points_csv",
    "write_calibration",
    "write_points_csv",
]
