"""The drift check: is the robot still what its calibration says? A few poses, a chi-square test."""

from scara_cpa_ros.drift.check import FALSE_ALARM, DriftReport, Suspect, drift_check, usable_for_drift
from scara_cpa_ros.drift.poses import MAX_POSES, POSES, drift_poses

__all__ = [
    "FALSE_ALARM",
    "MAX_POSES",
    "POSES",
    "DriftReport",
    "Suspect",
    "drift_check",
    "drift_poses",
    "usable_for_drift",
]
