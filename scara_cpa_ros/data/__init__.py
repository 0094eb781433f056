"""Measured data: points tied to poses, the CSV files they come in, readings paired with poses by stamp."""

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.data.points_csv import read_joints_csv, read_points_csv, write_points_csv
from scara_cpa_ros.data.tied_points import TiedPoints

__all__ = [
    "PointSet",
    "TiedPoints",
    "read_joints_csv",
    "read_points_csv",
    "write_points_csv",
]
