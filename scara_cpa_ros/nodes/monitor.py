"""monitor: what the campaign command watches, read through the statuses' and documents' decoders: the
sequencer's and the verifier's progress, the identification's and the recorder's statuses, the latched
calibration and verification."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any, Generic, TypeVar

from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import String

from scara_cpa_ros.bag.status import RecorderStatus
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.identification.status import CalibrationStatus
from scara_cpa_ros.nodes.base import LeanNode
from scara_cpa_ros.nodes.diagnostics import status_report
from scara_cpa_ros.nodes.qos import LATCHED, RELIABLE
from scara_cpa_ros.sequencing.status import SequencerStatus
from scara_cpa_ros.status import Level, StatusReport
from scara_cpa_ros.topics import (
    CALIBRATION_RESULT,
    CALIBRATION_STATUS,
    RECORDER_STATUS,
    SEQUENCER_STATUS,
    TRACKER_STATUS,
    VERIFICATION_RESULT,
    VERIFICATION_STATUS,
)
from scara_cpa_ros.verification.document import VerificationDocument
from scara_cpa_ros.verification.status import VerifierStatus

S = TypeVar("S", SequencerStatus, VerifierStatus, CalibrationStatus, RecorderStatus)


class StatusWatch(Generic[S]):
    """The last status of a node, decoded, and each of its WARN and ERROR lines in order (`problems`, which
    the reader empties), so that none is lost between two looks."""

    def __init__(self, decode: Callable[[StatusReport], S]) -> None:
        self._decode: Callable[[StatusReport], S] = decode
        self.last: S | None = None
        self.problems: list[tuple[Level, str]] = []

    def take(self, array: DiagnosticArray) -> None:
        for status in array.status:
            report = status_report(status)
            self.last = self._decode(report)
            if report.level in (Level.WARN, Level.ERROR):
                self.problems.append((report.level, report.message))

    @property
    def error(self) -> str | None:
        """The last status's text when it is an ERROR."""
        return self.last.message if self.last is not None and self.last.level == Level.ERROR else None


class CampaignMonitor(LeanNode):
    """Keeps the sequencer's, the verifier's and the identification's last status, and the calibration and
    verification documents it received; a document or status it cannot read is `refused`."""

    def __init__(self) -> None:
        super().__init__("campaign_monitor")
        self.sequencer = StatusWatch(SequencerStatus.from_report)
        self.verifier = StatusWatch(VerifierStatus.from_report)
        self.identification = StatusWatch(CalibrationStatus.from_report)
        self.recorder = StatusWatch(RecorderStatus.from_report)
        self.calibration: CalibrationDocument | None = None
        self.verification: VerificationDocument | None = None
        self.refused: str | None = None
        for topic, watch in ((SEQUENCER_STATUS, self.sequencer), (VERIFICATION_STATUS, self.verifier),
                             (CALIBRATION_STATUS, self.identification), (RECORDER_STATUS, self.recorder)):  # fmt: skip
            self.create_subscription(DiagnosticArray, topic, self._guarded(watch.take), LATCHED)
        self.tracker_ready = False
        """Whether the tracker driver has said it is `ready` (leica_tracker, once connected and set up)."""
        self.create_subscription(DiagnosticArray, TRACKER_STATUS, self._guarded(self._on_tracker), RELIABLE)
        self.create_subscription(String, CALIBRATION_RESULT, self._guarded(self._on_calibration), LATCHED)
        self.create_subscription(String, VERIFICATION_RESULT, self._guarded(self._on_verification), LATCHED)

    def _guarded(self, take: Callable[[Any], None]) -> Callable[[Any], None]:
        """`take`, with what it cannot read kept as `refused` rather than raised in the executor."""

        def guarded(message: Any) -> None:
            try:
                take(message)
            except (ScaraCpaError, ValueError) as error:
                self.refused = str(error)

        return guarded

    def _on_tracker(self, array: DiagnosticArray) -> None:
        self.tracker_ready = self.tracker_ready or any(
            status_report(s).message.startswith("ready") for s in array.status
        )

    def _on_calibration(self, message: String) -> None:
        self.calibration = decode_calibration(json.loads(message.data), CALIBRATION_RESULT)

    def _on_verification(self, message: String) -> None:
        self.verification = VerificationDocument.decode(json.loads(message.data), VERIFICATION_RESULT)
