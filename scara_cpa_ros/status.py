"""Status levels and the shape of a status, as diagnostic_msgs/DiagnosticStatus carries one (no ROS)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import IntEnum

from scara_cpa_ros.errors import StatusError


class Level(IntEnum):
    """The levels of diagnostic_msgs/DiagnosticStatus: the one vocabulary of every status and log line."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3
    """No news: diagnostic_msgs' fourth level (none of this package's nodes publishes it)."""


@dataclass(frozen=True)
class StatusReport:
    """A status as it crosses a process: its level, its text and its values (key -> text)."""

    level: Level
    message: str
    values: Mapping[str, str] = field(default_factory=dict)

    def value(self, key: str) -> str:
        """The value of `key`; '' when the status does not carry it."""
        return self.values.get(key, "")


@dataclass(frozen=True)
class Log:
    """A line for the log, at its level."""

    level: Level
    text: str


def optional_number(text: str) -> float | None:
    """A status value that is a number or empty (not known yet)."""
    return float(text) if text else None


def whole_number(text: str) -> int:
    """A status value that is a count; 0 when the status does not carry it."""
    return int(text) if text else 0


@dataclass(frozen=True)
class Answer:
    """The reply to an operator's request (a std_srvs/Trigger's or SetBool's success and message)."""

    success: bool
    message: str


def _count(report: StatusReport, key: str) -> int:
    text = report.value(key)
    if not text.isdecimal():
        raise StatusError(f"not a tracker status: {key} is {text!r}, not a decimal count")
    return int(text)


@dataclass(frozen=True)
class TrackerStatus:
    """A tracker driver's status on /laser_tracker/status (msg_docs/tracker_driver.md, clause 9): what happened,
    the readings published and lost so far, and what this package's drivers add (the readings streamed, the
    packets dropped, the instrument)."""

    level: Level
    message: str
    readings: int
    lost: int
    streamed: int | None = None
    dropped: int | None = None
    """Packets set aside (leica_tracker: a measurement the tracker did not flag as good)."""
    instrument: str = ""
    """The instrument, its make and type, as a report names it ('' when the driver does not say)."""

    def report(self) -> StatusReport:
        counts = {"readings": self.readings, "lost": self.lost, "streamed": self.streamed, "dropped": self.dropped}
        values = {key: str(count) for key, count in counts.items() if count is not None}
        named = {"instrument": self.instrument} if self.instrument else {}
        return StatusReport(self.level, self.message, values | named)

    @classmethod
    def from_report(cls, report: StatusReport) -> TrackerStatus:
        """The status a tracker driver published; a StatusError when it lacks `readings` or `lost` as decimal
        counts, or carries another count that is not one. The instrument is `model` in bags and drivers of
        before 2026-12-25."""
        optional = {key: _count(report, key) if report.value(key) else None for key in ("streamed", "dropped")}
        return cls(report.level, report.message, _count(report, "readings"), _count(report, "lost"),
                   optional["streamed"], optional["dropped"],
                   report.value("instrument") or report.value("model"))  # fmt: skip
