"""What the registry keeps: a calibration with its campaign, a drift check; each as given and as stored."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import Any

from scara_cpa_ros.files import load_yaml


@dataclass(frozen=True)
class CalibrationEntry:
    """A calibration to record, with the campaign it came from (None where it is not known)."""

    serial: str
    robot_name: str
    robot_description: str
    """The robot description file's text."""
    document: str
    """The calibration file's text, kept whole: `registry get` gives it back as it was."""
    method: str
    points: int
    sigma_m: float | None
    campaign_id: str | None
    """The plan's campaign id; None for a calibration made from a points CSV."""
    date_ns: int
    """When the campaign measured (its bag's start), else when the calibration was recorded."""
    plan: str | None
    tracker: str | None
    bag_path: str | None
    bag_sha256: str | None
    iso9283: str | None
    """The campaign's verification document (JSON), when it had a pose test."""

    @property
    def document_sha256(self) -> str:
        return document_sha256(self.document)


@dataclass(frozen=True)
class StoredCalibration(CalibrationEntry):
    id: int
    recorded_ns: int
    software: str | None
    """The scara_cpa_ros version that recorded it (None: recorded before schema 0002)."""


@dataclass(frozen=True)
class DriftCheckEntry:
    """A drift check's verdict against the calibration it checked."""

    serial: str
    calibration_id: int
    checked_ns: int
    changed: bool
    statistic: float
    threshold: float
    false_alarm: float
    poses: int
    largest_deviation_m: float
    document: str
    """The check's whole report (JSON: drift.DriftReport's encoding)."""


@dataclass(frozen=True)
class StoredDriftCheck(DriftCheckEntry):
    id: int


@dataclass(frozen=True)
class RobotSummary:
    serial: str
    name: str
    first_recorded_ns: int
    calibrations: int
    drift_checks: int


@dataclass(frozen=True)
class Recorded:
    """What recording did: the calibration's id, and whether it was new (False: it was there already)."""

    id: int
    new: bool


def document_sha256(text: str) -> str:
    """The SHA-256 of a calibration document's content (its YAML read, then written as sorted JSON): the same
    calibration whatever its layout."""
    content: Any = load_yaml(text)
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()
