"""The verifier's status (/verification/status): one typed structure, its text and values made by one encoder."""

from __future__ import annotations

from dataclasses import dataclass

from scara_cpa_ros.errors import StatusError
from scara_cpa_ros.sequencing.status import SequencerStatus
from scara_cpa_ros.status import Level, StatusReport, optional_number, whole_number
from scara_cpa_ros.verification.procedure import PASSES

WAITING = "waiting"
DONE = "done"
PHASES = (WAITING, *PASSES, DONE)
"""Where a pose test is: waiting for its calibration, in one of its passes, done."""


@dataclass(frozen=True)
class VerifierStatus:
    phase: str
    """One of PHASES."""
    level: Level
    detail: str
    """What the status says outside a pass (in a pass, the pass's own status says it)."""
    stops: SequencerStatus | None
    """The status of the pass under way (its eta_s, the pass's own, is not carried)."""
    measured: int
    """Stops measured in the whole test (both passes)."""
    total: int
    eta_s: float | None
    """Time left in the whole test, s; None before the pace is known."""

    @property
    def message(self) -> str:
        return self.detail if self.stops is None else f"{self.phase} pass, {self.stops.message}"

    @property
    def values(self) -> dict[str, str]:
        stops = {key: "" for key in ("state", "stop", "stops", "lost_readings")}
        if self.stops is not None:
            stops = {key: value for key, value in self.stops.values.items() if key in stops}
        return {
            "pass": self.phase,
            **stops,
            "measured": str(self.measured),
            "total": str(self.total),
            "eta_s": "" if self.eta_s is None else f"{self.eta_s:.1f}",
        }

    @property
    def progress(self) -> tuple[int, int, float | None]:
        """Stops measured in the whole test, its stops, time left."""
        return self.measured, self.total, self.eta_s

    def report(self) -> StatusReport:
        return StatusReport(self.level, self.message, self.values)

    @classmethod
    def from_report(cls, report: StatusReport) -> VerifierStatus:
        """The status a verifier published; a StatusError when it is not one."""
        phase = report.value("pass")
        try:
            if phase not in PHASES:
                raise ValueError(phase)
            stops = None
            if phase in PASSES:
                prefix = f"{phase} pass, "
                if not report.message.startswith(prefix):
                    raise ValueError(report.message)
                pass_values = {**report.values, "eta_s": ""}  # the values' eta_s is the whole test's
                stops = SequencerStatus.from_report(
                    StatusReport(report.level, report.message.removeprefix(prefix), pass_values)
                )
            detail = report.message if stops is None else ""
            measured, total = whole_number(report.value("measured")), whole_number(report.value("total"))
            return cls(phase, report.level, detail, stops, measured, total, optional_number(report.value("eta_s")))
        except (ValueError, StatusError):
            raise StatusError(f"not a verifier status: {report.message!r} {dict(report.values)}") from None
