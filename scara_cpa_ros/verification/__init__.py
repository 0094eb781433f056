"""Verification after a calibration: ISO 9283's pose characteristics, free of ROS."""

from scara_cpa_ros.verification.iso9283 import PoseCharacteristics, Stabilisation, pose_characteristics, stabilisation

__all__ = ["PoseCharacteristics", "Stabilisation", "pose_characteristics", "stabilisation"]
