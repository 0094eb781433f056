"""Verification after a calibration: ISO 9283's pose test, its figures and its document, free of ROS."""

from scara_cpa_ros.verification.document import (
    ApproachRecord,
    PassFigures,
    PositionFigures,
    VerificationDocument,
    summary_table,
)
from scara_cpa_ros.verification.evaluation import Approach, attained_in_base, evaluate
from scara_cpa_ros.verification.iso9283 import PoseCharacteristics, Stabilisation, pose_characteristics, stabilisation
from scara_cpa_ros.verification.positions import NAMES, PoseTestPositions, iso_positions
from scara_cpa_ros.verification.procedure import PASSES, REPORTED, PoseTest
from scara_cpa_ros.verification.run import Finished, PoseTestRun, PublishStop, RunSettings
from scara_cpa_ros.verification.status import VerifierStatus

__all__ = [
    "NAMES",
    "PASSES",
    "REPORTED",
    "Approach",
    "ApproachRecord",
    "Finished",
    "PassFigures",
    "PoseCharacteristics",
    "PoseTest",
    "PoseTestPositions",
    "PoseTestRun",
    "PositionFigures",
    "PublishStop",
    "RunSettings",
    "Stabilisation",
    "VerificationDocument",
    "VerifierStatus",
    "attained_in_base",
    "evaluate",
    "iso_positions",
    "pose_characteristics",
    "stabilisation",
    "summary_table",
]
