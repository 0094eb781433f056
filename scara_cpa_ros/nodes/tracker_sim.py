"""tracker_sim: a simulated laser tracker that measures the target on request, with a real one's errors."""

from __future__ import annotations

import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.task import Future
from rclpy.timer import Timer
from sensor_msgs.msg import PointCloud2
from std_srvs.srv import SetBool, Trigger

from scara_cpa_ros.frames import TRACKER_FRAME
from scara_cpa_ros.graph.parameters import TrackerSimParameters
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.diagnostics import diagnostic
from scara_cpa_ros.nodes.messages import stated_covariance, stream_cloud, to_stamp
from scara_cpa_ros.nodes.qos import RELIABLE, STREAMED, TIED
from scara_cpa_ros.sim.instruments import InstrumentClock, TrackerNoise
from scara_cpa_ros.sim.tracker import SimulatedTracker, TrackerSettings
from scara_cpa_ros.stamps import NS_PER_S, stamp_ns
from scara_cpa_ros.status import Level, TrackerStatus
from scara_cpa_ros.topics import (
    SIM_TRUE_TARGET,
    TRACKER_CONTINUOUS,
    TRACKER_MEASURE,
    TRACKER_POINT,
    TRACKER_POINT_COVARIANCE,
    TRACKER_STATUS,
    TRACKER_STREAM,
    measure_reply,
    stream_points,
)

INSTRUMENT = "simulated laser tracker (Leica AT901-class noise)"
"""What the tracker says it is (the `instrument` value of its status), as a report names it."""

BATCH_S = 0.02
"""Wall time between two batches of readings, as scara_sim's batches of the true target come (its TICK_S): a
tick between two would find nothing new."""


class TrackerSim(ScaraCpaNode):
    """Answers /laser_tracker/measure with a reading on /laser_tracker/point, or says why there is none."""

    NODE_NAME = "tracker_sim"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare(TrackerSimParameters())
        settings = TrackerSettings(
            TrackerNoise(p.range_std_m, p.range_std_per_m, p.angle_std_rad, p.reseat_std_m),
            # Every stamp the tracker gives is on its own clock, the robot's (this node's) offset from it.
            InstrumentClock(p.clock_offset_s, p.clock_drift_ppm, p.stamp_jitter_s),
            p.beam_break_probability, round(p.measurement_time_s * NS_PER_S), p.reseat_radius_m,
            int(p.max_target_age_s * NS_PER_S), p.continuous_rate_hz,
        )  # fmt: skip
        self.tracker = SimulatedTracker(settings, np.random.default_rng(p.seed), self.get_clock().now().nanoseconds)
        self.point_pub = self.create_publisher(PointStamped, TRACKER_POINT, TIED)
        self.covariance_pub = self.create_publisher(PoseWithCovarianceStamped, TRACKER_POINT_COVARIANCE, TIED)
        self.status_pub = self.create_publisher(DiagnosticArray, TRACKER_STATUS, RELIABLE)
        self.create_subscription(PointCloud2, SIM_TRUE_TARGET, self._on_target, STREAMED)
        # Reentrant: a measurement under way waits in its callback, and other requests must not wait behind it.
        self.create_service(Trigger, TRACKER_MEASURE, self._measure, callback_group=ReentrantCallbackGroup())
        self.stream_pub = self.create_publisher(PointCloud2, TRACKER_STREAM, STREAMED)
        self.create_service(SetBool, TRACKER_CONTINUOUS, self._on_continuous)
        self.continuous_timer: Timer | None = None
        self.continuous_status_timer: Timer | None = None
        self.stream_rate = p.stream_rate_hz
        self.stream_subscribers = p.stream_wait_for_subscribers
        self.stream_count = p.stream_count
        self.streamed = 0
        self.stream_next_ns: int | None = None
        if self.stream_rate > 0:
            # Continuous mode: readings at stream_rate_hz, published in batches every BATCH_S.
            self.create_timer(BATCH_S, self._stream)
            self.create_timer(1.0, lambda: self._status(Level.OK, f"streaming at {self.stream_rate:g} Hz"))

    def _on_target(self, batch: PointCloud2) -> None:
        self.tracker.target.add(*stream_points(stamp_ns(batch.header.stamp), bytes(batch.data)))
        self._publish_measured()

    def _status(self, level: Level, message: str) -> None:
        tracker = self.tracker
        status = TrackerStatus(level, message, tracker.readings, tracker.lost, self.streamed, instrument=INSTRUMENT)
        self.status_pub.publish(diagnostic(self, "laser_tracker", status.report()))

    def _on_continuous(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        rate = f"{self.tracker.settings.continuous_rate_hz:g} Hz on {TRACKER_STREAM}"
        # A wake-up every BATCH_S while it streams (and publishes what it took), the status every second while on.
        if request.data and self.continuous_timer is None:
            self.continuous_timer = self.create_timer(BATCH_S, self._continuous_batch)
        if request.data and self.continuous_status_timer is None:
            streaming = f"streaming at {rate}"
            self.continuous_status_timer = self.create_timer(1.0, lambda: self._status(Level.OK, streaming))
        self.tracker.switch_continuous(bool(request.data), self.get_clock().now().nanoseconds)
        state = f"on at {rate}" if self.tracker.continuous.on else "off"
        response.success, response.message = True, f"continuous mode {state}"
        self._status(Level.OK, response.message)
        self._continuous_batch()
        return response

    def _readings_since(self, next_ns: int, rate: float, most: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The readings due at `rate` from the instant next_ns up to the newest true position known (at most
        `most`): their instants (n,), ns, and positions (n, 3), each of where the target was at its instant.
        Timed by the clock, not by the timer's ticks, so that a late tick neither overlaps the batch before
        nor leaves a gap."""
        spacing = NS_PER_S / rate
        elapsed = min(self.get_clock().now().nanoseconds, self.tracker.target.latest_ns) - next_ns
        count = int(elapsed // spacing) + 1 if elapsed >= 0 else 0
        count = count if most is None else min(count, most)
        stamps = next_ns + np.round(np.arange(count) * spacing).astype(np.int64)
        return stamps, self.tracker.readings_at(stamps)

    def _continuous_batch(self) -> None:
        """Continuous mode: every BATCH_S, the readings since the last batch in one PointCloud2."""
        due, stamped, readings = self.tracker.continuous_due(self.get_clock().now().nanoseconds)
        if due.lost:
            self._status(Level.WARN, f"{due.lost} continuous readings lost: the true target at their instants is "
                                     "no longer known (the simulation fell behind)")  # fmt: skip
        if due.broke:
            self._status(Level.WARN, "beam break: the stream stopped; switch the continuous mode off and on again")
        continuous = self.tracker.continuous
        if not continuous.active and self.continuous_timer is not None:
            self.destroy_timer(self.continuous_timer)
            self.continuous_timer = None
        if not continuous.on and self.continuous_status_timer is not None:
            self.destroy_timer(self.continuous_status_timer)
            self.continuous_status_timer = None
        if not len(stamped):
            return
        offsets = (stamped - stamped[0]) / NS_PER_S
        self.stream_pub.publish(stream_cloud(int(stamped[0]), offsets, readings, TRACKER_FRAME))
        self.streamed += len(stamped)

    def _stream(self) -> None:
        if not self.tracker.target.latest_ns or (
            self.streamed == 0 and self.point_pub.get_subscription_count() < self.stream_subscribers
        ):
            return
        if self.stream_next_ns is None:
            self.stream_next_ns = self.get_clock().now().nanoseconds
        most = self.stream_count - self.streamed if self.stream_count else None
        stamps, readings = self._readings_since(self.stream_next_ns, self.stream_rate, most)
        if not len(stamps):
            return
        self.stream_next_ns = int(stamps[-1] + round(NS_PER_S / self.stream_rate))
        for stamp, p in zip(self.tracker.stamped(stamps), readings, strict=True):
            reading = PointStamped()
            reading.header.stamp = to_stamp(int(stamp))
            reading.header.frame_id = TRACKER_FRAME
            reading.point.x, reading.point.y, reading.point.z = (float(c) for c in p)
            self.point_pub.publish(reading)
            self.streamed += 1
        if self.stream_count and self.streamed >= self.stream_count:
            sys.stderr.write(f"tracker_sim: streamed {self.streamed} readings: stream_count reached\n")
            sys.stderr.flush()

    async def _measure(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        """A measurement of measurement_time_s: answered at its end, its reading stamped at its middle (a fast
        point averages the samples of its window)."""
        start_ns = self.get_clock().now().nanoseconds
        if self.tracker.beam_breaks():
            response.success, response.message = False, "beam break: no reading, measure again"
        elif measurement_ns := self.tracker.settings.measurement_ns:
            await self._elapsed(measurement_ns)
        if not response.message and not self.tracker.in_view(self.get_clock().now().nanoseconds):
            response.success, response.message = False, "no target in view: the target position is not known"
        if response.message:
            self._status(Level.WARN, response.message)
            return response
        stamp = self.tracker.measured(start_ns)
        response.success, response.message = True, measure_reply(stamp)
        self._publish_measured()
        return response

    def _elapsed(self, duration_ns: int) -> Future:
        """A future done once `duration_ns` has passed on this node's clock."""
        done = Future(executor=self.executor)

        def fire() -> None:
            self.destroy_timer(timer)
            done.set_result(None)

        timer = self.create_timer(duration_ns / NS_PER_S, fire)
        return done

    def _publish_measured(self) -> None:
        """Each reading taken, once where the target was at its instant is known (scara_sim's next batch of
        the true target)."""
        for measured in self.tracker.readings_due(self.get_clock().now().nanoseconds):
            reading = PointStamped()
            reading.header.stamp = to_stamp(measured.stamp_ns)
            reading.header.frame_id = TRACKER_FRAME
            reading.point.x, reading.point.y, reading.point.z = (float(c) for c in measured.p_tracker)
            self.point_pub.publish(reading)
            self.covariance_pub.publish(stated_covariance(reading, measured.covariance))
            self._status(Level.OK, f"reading {self.tracker.readings}")

    def close(self) -> None:
        if self.streamed and not self.stream_count:
            sys.stderr.write(f"tracker_sim: streamed {self.streamed} readings\n")


def main(args: list[str] | None = None) -> int:
    return run(TrackerSim, args)


if __name__ == "__main__":
    raise SystemExit(main())
