"""The sequencer's status (/sequencer/status): one typed structure, its text and values made by one encoder."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from scara_cpa_ros.errors import StatusError
from scara_cpa_ros.status import Level, StatusReport, optional_number, whole_number


class State(Enum):
    WAITING = "waiting"
    """For the start, or (after a resume) for the robot and tracker to be there."""
    MOVING = "moving"
    """Commanded to the stop's pose, not yet still there."""
    MEASURING = "measuring"
    """Still; the tracker was asked to measure."""
    READING = "reading"
    """The tracker measured; waiting for its reading and for a still joint state after it."""
    SWEEPING = "sweeping"
    """A continuous sweep: the tracker's continuous mode switched, the robot sweeping out and back."""
    PAUSED = "paused"
    DONE = "done"
    ABORTED = "aborted"


@dataclass(frozen=True)
class SequencerStatus:
    """Where a run of stops is: its state and what it waits for, the stops done, the time left."""

    state: State
    detail: str
    """What the state is about, e.g. `stop 12 of 56 (sweep 1)`."""
    level: Level
    stop: int
    """Stops done."""
    stops: int
    lost_readings: int
    eta_s: float | None
    """Time left, s; None before the first stop of this run is done."""

    @property
    def message(self) -> str:
        """Always `<state>: <what>`."""
        return f"{self.state.value}: {self.detail}"

    @property
    def values(self) -> dict[str, str]:
        return {
            "state": self.state.value,
            "stop": str(self.stop),
            "stops": str(self.stops),
            "lost_readings": str(self.lost_readings),
            "eta_s": "" if self.eta_s is None else f"{self.eta_s:.1f}",
        }

    @property
    def progress(self) -> tuple[int, int, float | None]:
        """Stops done, stops, time left."""
        return self.stop, self.stops, self.eta_s

    def report(self) -> StatusReport:
        return StatusReport(self.level, self.message, self.values)

    @classmethod
    def from_report(cls, report: StatusReport) -> SequencerStatus:
        """The status a sequencer published; a StatusError when it is not one."""
        try:
            state = State(report.value("state"))
            prefix = f"{state.value}: "
            if not report.message.startswith(prefix):
                raise ValueError(report.message)
            return cls(
                state,
                report.message.removeprefix(prefix),
                report.level,
                whole_number(report.value("stop")),
                whole_number(report.value("stops")),
                whole_number(report.value("lost_readings")),
                optional_number(report.value("eta_s")),
            )
        except ValueError:
            raise StatusError(f"not a sequencer status: {report.message!r} {dict(report.values)}") from None
