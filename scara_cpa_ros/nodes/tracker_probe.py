"""tracker_probe: calls a tracker driver's measure service and keeps everything it sees (for check-tracker)."""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from rclpy.executors import Executor
from rclpy.node import Node
from std_srvs.srv import Trigger

from scara_cpa_ros.checks import Exchange, Reading, Status, TrackerObservation
from scara_cpa_ros.nodes.diagnostics import status_report
from scara_cpa_ros.nodes.messages import reading_of
from scara_cpa_ros.nodes.qos import RELIABLE
from scara_cpa_ros.topics import TRACKER_MEASURE, TRACKER_POINT, TRACKER_STATUS

SERVICE_WAIT_S = 10.0
REPLY_WAIT_S = 3.0
AFTER_S = 2.5
"""How long readings and statuses are collected after the last reply."""


class TrackerProbe(Node):
    """A client of /laser_tracker/measure that records the replies, readings and statuses it sees."""

    def __init__(self) -> None:
        super().__init__("tracker_probe")
        self.client = self.create_client(Trigger, TRACKER_MEASURE)
        self.observation = TrackerObservation(service_found=False)
        self.topics = [
            self.create_subscription(PointStamped, TRACKER_POINT, self._on_reading, RELIABLE),
            self.create_subscription(DiagnosticArray, TRACKER_STATUS, self._on_status, RELIABLE),
        ]

    def _now(self) -> int:
        return self.get_clock().now().nanoseconds

    def _on_reading(self, reading: PointStamped) -> None:
        stamp, p = reading_of(reading)
        self.observation.readings.append(Reading(self._now(), stamp, reading.header.frame_id, p))

    def _on_status(self, array: DiagnosticArray) -> None:
        for status in array.status:
            report = status_report(status)
            self.observation.statuses.append(Status(self._now(), report.level, report.message, dict(report.values)))

    def probe(self, executor: Executor, samples: int) -> TrackerObservation:
        """Waits for the service, then measures `samples` times, one after another."""
        deadline = time.monotonic() + SERVICE_WAIT_S
        while not self.client.service_is_ready() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        self.observation.service_found = self.client.service_is_ready()
        if not self.observation.service_found:
            return self.observation
        # The reading and status topics matched too (on a loaded machine, well after the service), or the check
        # counts readings published before it listened as missing; a driver without them is told by the check.
        while not all(t.get_publisher_count() for t in self.topics) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        _spin(executor, 0.5)
        for _ in range(samples):
            exchange = Exchange(self._now())
            self.observation.exchanges.append(exchange)
            future = self.client.call_async(Trigger.Request())
            end = time.monotonic() + REPLY_WAIT_S
            while not future.done() and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.01)
            if future.done() and future.result() is not None:
                exchange.replied_ns = self._now()
                exchange.success, exchange.message = future.result().success, future.result().message
            _spin(executor, 0.05)
        _spin(executor, AFTER_S)
        return self.observation


def _spin(executor: Executor, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
