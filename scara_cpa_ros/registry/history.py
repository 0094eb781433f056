"""A robot's history: its calibrations in time order, how each parameter and the predicted target moved from one
to the next (with the significance of the move), and the drift checks in between."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from scara_cpa_ros.files import load_yaml
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.identification.uncertainty import position_jacobian
from scara_cpa_ros.model.vector_model import parameter_unit
from scara_cpa_ros.planning.observability import check_poses
from scara_cpa_ros.registry.records import StoredCalibration, StoredDriftCheck
from scara_cpa_ros.robot import robot_from_document

POSES = 2000
"""Poses across the joint limits over which the predicted target's change is taken."""


@dataclass(frozen=True)
class ParameterStep:
    """A parameter of one calibration (SI), and its change from the previous calibration with that change's std."""

    name: str
    unit: str
    value: float
    std: float | None
    change: float | None
    change_std: float | None

    @property
    def significance(self) -> float | None:
        """The change over its combined std, signed as the change: beyond 3 either way, the robot moved more than
        the calibrations can tell. None for the first calibration, and for a parameter both fix by convention
        (its std 0: there is no figure)."""
        if self.change is None or not self.change_std:
            return None
        return self.change / self.change_std


@dataclass(frozen=True)
class PositionChange:
    """The largest change of the target's predicted position in the robot's base frame between two consecutive
    calibrations, over the joint limits: its size, its standard uncertainty along it, and the pose."""

    largest_m: float
    u_m: float | None
    q: np.ndarray


@dataclass(frozen=True)
class HistoryEntry:
    calibration: StoredCalibration
    document: CalibrationDocument
    parameters: tuple[ParameterStep, ...]
    position_change: PositionChange | None
    """From the previous calibration; None for the first."""


@dataclass(frozen=True)
class History:
    serial: str
    entries: tuple[HistoryEntry, ...]
    drift_checks: tuple[StoredDriftCheck, ...]

    def encode(self) -> dict[str, Any]:
        """The history as `history --json` prints it (history.md)."""
        return {
            "format": "scara_cpa_ros/history", "format_version": 1, "serial": self.serial,
            "calibrations": [_encode_entry(e) for e in self.entries],
            "drift_checks": [
                {"id": c.id, "calibration_id": c.calibration_id, "checked_ns": c.checked_ns, "changed": c.changed,
                 "statistic": c.statistic, "threshold": c.threshold, "false_alarm": c.false_alarm, "poses": c.poses,
                 "largest_deviation_m": c.largest_deviation_m}
                for c in self.drift_checks
            ],
        }  # fmt: skip


def _encode_entry(entry: HistoryEntry) -> dict[str, Any]:
    c, change = entry.calibration, entry.position_change
    return {
        "id": c.id, "campaign_id": c.campaign_id, "date_ns": c.date_ns, "method": c.method, "points": c.points,
        "sigma_m": c.sigma_m, "bag": c.bag_path,
        "parameters": {
            p.name: {"value": p.value, "std": p.std, "unit": p.unit, "change": p.change, "change_std": p.change_std,
                     "significance": p.significance}
            for p in entry.parameters
        },
        "position_change": None if change is None else
        {"largest_m": change.largest_m, "u_m": change.u_m, "q": change.q.tolist()},
    }  # fmt: skip


def _document(calibration: StoredCalibration) -> CalibrationDocument:
    return decode_calibration(load_yaml(calibration.document), f"registry calibration #{calibration.id}")


def _steps(document: CalibrationDocument, before: CalibrationDocument | None) -> tuple[ParameterStep, ...]:
    steps = []
    for name, value in document.model.parameters.items():
        std = document.std.get(name)
        change = change_std = None
        if before is not None and name in before.model.parameters:
            change = value - before.model.parameters[name]
            previous = before.std.get(name)
            change_std = None if std is None or previous is None else math.hypot(std, previous)
        steps.append(ParameterStep(name, parameter_unit(name), value, std, change, change_std))
    return tuple(steps)


def _position_change(
    document: CalibrationDocument, before: CalibrationDocument, q: np.ndarray
) -> PositionChange | None:
    if document.model.joint_types != before.model.joint_types:
        return None
    change = document.model.target_in_base(q) - before.model.target_in_base(q)
    sizes = np.linalg.norm(change, axis=1)
    k = int(np.argmax(sizes))
    u = None
    if document.covariance is not None and before.covariance is not None and sizes[k] > 0:
        direction = change[k] / sizes[k]
        variance = 0.0
        for d in (document, before):
            assert d.covariance is not None
            J = position_jacobian(d.model, d.covariance.names, q[k], "base")[0]
            variance += float(direction @ J @ d.covariance.matrix @ J.T @ direction)
        u = math.sqrt(variance)
    return PositionChange(float(sizes[k]), u, q[k])


def robot_history(serial: str, calibrations: list[StoredCalibration], checks: list[StoredDriftCheck]) -> History:
    """The history of the robot's calibrations (oldest first) and drift checks."""
    entries: list[HistoryEntry] = []
    before: CalibrationDocument | None = None
    for calibration in calibrations:
        document = _document(calibration)
        change = None
        if before is not None:
            robot = robot_from_document(load_yaml(calibration.robot_description), Path("registry"))
            change = _position_change(document, before, check_poses(robot, POSES))
        entries.append(HistoryEntry(calibration, document, _steps(document, before), change))
        before = document
    return History(serial, tuple(entries), tuple(checks))
