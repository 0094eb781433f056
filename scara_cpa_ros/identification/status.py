"""The identification node's status (/calibration/status): one typed structure, its text and values made by
one encoder, so that a repeat carries the text of its values."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from scara_cpa_ros.errors import StatusError
from scara_cpa_ros.status import Level, StatusReport, optional_number, whole_number


class Phase(Enum):
    WAITING = "waiting"
    """For the campaign's plan (live)."""
    COLLECTING = "collecting"
    CALIBRATED = "calibrated"
    FAILED = "failed"
    """No calibration: the data cannot give one, or the plan or bag is unusable."""


@dataclass(frozen=True)
class Counts:
    """What every status of the node carries, the same keys in every message."""

    method: str
    points: int
    """Tied points so far; once calibrated, the points used."""
    stops: int
    """Stops in the campaign's plan (0 before it is known)."""
    quarantined: int
    readings_received: int
    mean_residual_mm: float | None = None
    max_residual_mm: float | None = None
    joint_states_received: int = 0
    """/joint_states taken (a continuous sweep's readings are tied to them)."""


@dataclass(frozen=True)
class CalibrationStatus:
    phase: Phase
    level: Level
    counts: Counts
    detail: str = ""
    """Calibrated: what follows `calibrated from N points` (readings left out, a file not written);
    waiting, failed: the whole text."""
    notice: str | None = None
    """An event of its own (a reading or point set aside, a recovery): the whole text, and not repeated."""

    @property
    def message(self) -> str:
        if self.notice is not None:
            return self.notice
        if self.phase == Phase.COLLECTING:
            return f"collecting: {self.counts.points} of {self.counts.stops} points"
        if self.phase == Phase.CALIBRATED:
            return f"calibrated from {self.counts.points} points{self.detail}"
        return self.detail

    @property
    def values(self) -> dict[str, str]:
        counts = self.counts
        return {
            "method": counts.method,
            "state": self.phase.value,
            "points": str(counts.points),
            "stops": str(counts.stops),
            "quarantined": str(counts.quarantined),
            "readings_received": str(counts.readings_received),
            "mean_residual_mm": "" if counts.mean_residual_mm is None else f"{counts.mean_residual_mm:.4f}",
            "max_residual_mm": "" if counts.max_residual_mm is None else f"{counts.max_residual_mm:.4f}",
            "joint_states_received": str(counts.joint_states_received),
        }

    def report(self) -> StatusReport:
        return StatusReport(self.level, self.message, self.values)

    @classmethod
    def from_report(cls, report: StatusReport) -> CalibrationStatus:
        """The status an identification node published; a StatusError when it is not one. What the text
        says beyond its values comes back as the notice."""
        try:
            phase = Phase(report.value("state"))
            counts = Counts(
                report.value("method"),
                whole_number(report.value("points")),
                whole_number(report.value("stops")),
                whole_number(report.value("quarantined")),
                whole_number(report.value("readings_received")),
                optional_number(report.value("mean_residual_mm")),
                optional_number(report.value("max_residual_mm")),
                whole_number(report.value("joint_states_received")),
            )
        except ValueError:
            raise StatusError(f"not a calibration status: {report.message!r} {dict(report.values)}") from None
        plain = cls(phase, report.level, counts)
        if phase == Phase.CALIBRATED and report.message.startswith(plain.message):
            return cls(phase, report.level, counts, report.message.removeprefix(plain.message))
        if phase in (Phase.WAITING, Phase.FAILED):
            return cls(phase, report.level, counts, report.message)
        return plain if report.message == plain.message else cls(phase, report.level, counts, notice=report.message)
