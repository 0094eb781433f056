"""The calibration registry: every calibration and drift check of every robot, in SQLite or PostgreSQL."""

from scara_cpa_ros.registry.entry import calibration_entry
from scara_cpa_ros.registry.location import ENVIRONMENT, display, registry_url
from scara_cpa_ros.registry.records import (
    CalibrationEntry,
    DriftCheckEntry,
    Recorded,
    RobotSummary,
    StoredCalibration,
    StoredDriftCheck,
    document_sha256,
)
from scara_cpa_ros.registry.schema import SCHEMA_HEAD
from scara_cpa_ros.registry.store import Registry

__all__ = [
    "ENVIRONMENT",
    "SCHEMA_HEAD",
    "CalibrationEntry",
    "DriftCheckEntry",
    "Recorded",
    "Registry",
    "RobotSummary",
    "StoredCalibration",
    "StoredDriftCheck",
    "calibration_entry",
    "display",
    "document_sha256",
    "registry_url",
]
