"""monitor: what the campaign command watches: the sequencer's progress and the latched calibration."""

from __future__ import annotations

import json

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from std_msgs.msg import String

from scara_cpa_ros.nodes.common import ERROR, LATCHED, WARN
from scara_cpa_ros.topics import CALIBRATION_RESULT, CALIBRATION_STATUS, SEQUENCER_STATUS


class CampaignMonitor(Node):
    """Keeps the last sequencer status, calibration status and calibration document it received, and
    every sequencer WARN or ERROR in order (`problems`), so that none is lost between two looks."""

    def __init__(self) -> None:
        super().__init__("campaign_monitor")
        self.progress: dict[str, str] = {}
        self.problems: list[tuple[str, str]] = []
        """(WARN or ERROR, message) of each sequencer status of that level, oldest first; the reader empties it."""
        self.calibration_message = ""
        self.calibration_error = False
        self.result: dict | None = None
        self.create_subscription(DiagnosticArray, SEQUENCER_STATUS, self._on_sequencer, LATCHED)
        self.create_subscription(DiagnosticArray, CALIBRATION_STATUS, self._on_calibration_status, LATCHED)
        self.create_subscription(String, CALIBRATION_RESULT, self._on_result, LATCHED)

    def _on_sequencer(self, array: DiagnosticArray) -> None:
        for status in array.status:
            self.progress = {kv.key: kv.value for kv in status.values}
            if status.level in (WARN, ERROR):
                self.problems.append(("ERROR" if status.level == ERROR else "WARN", status.message))

    def _on_calibration_status(self, array: DiagnosticArray) -> None:
        for status in array.status:
            self.calibration_message = status.message
            self.calibration_error = status.level == ERROR

    def _on_result(self, message: String) -> None:
        self.result = json.loads(message.data)
