"""Verification after a calibration: ISO 9283's test positions and pose characteristics, free of ROS."""

from scara_cpa_ros.verification.iso9283 import PoseCharacteristics, Stabilisation, pose_characteristics, stabilisation
from scara_cpa_ros.verification.positions import NAMES, PoseTestPositions, iso_positions

__all__ = [
    "NAMES",
    "PoseCharacteristics",
    "PoseTestPositions",
    "Stabilisation",
    "iso_positions",
    "pose_characteristics",
    "stabilisation",
]
