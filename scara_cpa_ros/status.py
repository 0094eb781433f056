"""Status levels and the shape of a status, as diagnostic_msgs/DiagnosticStatus carries one (no ROS)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import IntEnum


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
