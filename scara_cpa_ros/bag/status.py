"""The recorder's status (/recorder/status): one typed structure, its text and values made by one encoder."""

from __future__ import annotations

from dataclasses import dataclass

from scara_cpa_ros.errors import StatusError
from scara_cpa_ros.status import Level, StatusReport, whole_number


@dataclass(frozen=True)
class RecorderStatus:
    level: Level
    topics: tuple[str, ...]
    """The topics it records so far, in the order it found them."""
    messages: int
    """Messages written so far."""
    pid: int
    """The recorder's process: a recorder started again is told from the one before."""
    failure: str = ""
    """Why it stopped recording (an ERROR), if it did."""

    @property
    def message(self) -> str:
        return self.failure or f"recording {len(self.topics)} topics"

    @property
    def values(self) -> dict[str, str]:
        return {"topics": ",".join(self.topics), "messages": str(self.messages), "pid": str(self.pid)}

    def report(self) -> StatusReport:
        return StatusReport(self.level, self.message, self.values)

    @classmethod
    def from_report(cls, report: StatusReport) -> RecorderStatus:
        """The status a recorder published; a StatusError when it is not one."""
        topics = tuple(t for t in report.value("topics").split(",") if t)
        try:
            messages, pid = whole_number(report.value("messages")), whole_number(report.value("pid"))
        except ValueError:
            raise StatusError(f"not a recorder status: {report.message!r} {dict(report.values)}") from None
        failure = "" if report.message == f"recording {len(topics)} topics" else report.message
        return cls(report.level, topics, messages, pid, failure)
