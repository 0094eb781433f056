"""leica_tracker: a Leica laser tracker over emScon TPI (TCP) as the tracker driver contract's node
(msg_docs/tracker_driver.md); its logic is scara_cpa_ros.emscon.TpiDriver."""

from __future__ import annotations

import errno
import select
import socket
from collections.abc import Callable
from typing import Any, assert_never

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.service import Service
from rclpy.task import Future
from sensor_msgs.msg import PointCloud2
from std_srvs.srv import SetBool, Trigger

from scara_cpa_ros.emscon.coordinates import TrackerUnits
from scara_cpa_ros.emscon.driver import (
    Action,
    Batch,
    ContinuousAnswer,
    DriverSettings,
    MeasureAnswer,
    Reading,
    Reconnect,
    SendPacket,
    Status,
    TpiDriver,
)
from scara_cpa_ros.emscon.framing import PacketReader
from scara_cpa_ros.emscon.packets import AngleUnit, CoordinateSystemType, LengthUnit, decode, encode
from scara_cpa_ros.errors import ScaraCpaError, TpiError
from scara_cpa_ros.frames import TRACKER_FRAME
from scara_cpa_ros.graph.parameters import LeicaTrackerParameters
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.diagnostics import diagnostic, log_line
from scara_cpa_ros.nodes.messages import stated_covariance, stream_cloud, to_stamp
from scara_cpa_ros.nodes.qos import RELIABLE, STREAMED, TIED
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.status import Level, TrackerStatus
from scara_cpa_ros.topics import (
    TRACKER_CONTINUOUS,
    TRACKER_MEASURE,
    TRACKER_POINT,
    TRACKER_POINT_COVARIANCE,
    TRACKER_STATUS,
    TRACKER_STREAM,
)

POLL_S = 0.002
LENGTHS = {"m": LengthUnit.METER, "mm": LengthUnit.MILLIMETER, "um": LengthUnit.MICRON, "ft": LengthUnit.FOOT,
           "yd": LengthUnit.YARD, "in": LengthUnit.INCH}  # fmt: skip
ANGLES = {"rad": AngleUnit.RADIAN, "deg": AngleUnit.DEGREE, "gon": AngleUnit.GON}
SYSTEMS = {"RHR": CoordinateSystemType.RHR, "SCW": CoordinateSystemType.SCW}


def _choice(name: str, value: str, choices: dict[str, Any]) -> Any:
    if value not in choices:
        raise ScaraCpaError(f"parameter {name}: {value!r} is not one of {', '.join(choices)}")
    return choices[value]


class LeicaTracker(ScaraCpaNode):
    """Measures on /laser_tracker/measure, streams on /laser_tracker/continuous, through one TPI connection
    made again (with backoff) whenever it is lost."""

    NODE_NAME = "leica_tracker"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare(LeicaTrackerParameters())
        length, angle = _choice("length_unit", p.length_unit, LENGTHS), _choice("angle_unit", p.angle_unit, ANGLES)
        units = TrackerUnits(length, angle, _choice("coordinates", p.coordinates, SYSTEMS))
        self.address = (p.host, p.port)
        self.connect_timeout_ns = round(p.connect_timeout_s * NS_PER_S)
        self.driver = TpiDriver(DriverSettings(units, round(p.measurement_time_s * 1000),
                                               max(1, round(1000 / p.continuous_rate_hz)), p.packet_rate, p.reflector,
                                               p.initialize))  # fmt: skip
        self.instrument = f"Leica tracker over emScon TPI at {p.host}:{p.port}"
        self.point_pub = self.create_publisher(PointStamped, TRACKER_POINT, TIED)
        self.covariance_pub = self.create_publisher(PoseWithCovarianceStamped, TRACKER_POINT_COVARIANCE, TIED)
        self.stream_pub = self.create_publisher(PointCloud2, TRACKER_STREAM, STREAMED)
        self.status_pub = self.create_publisher(DiagnosticArray, TRACKER_STATUS, RELIABLE)
        self.group = ReentrantCallbackGroup()  # a request waits for the tracker in its callback; others go on
        self.offered: list[Service] = []
        """Offered while the tracker is ready only: without them the sequencer and the verifier wait, as for a
        silent tracker, rather than spend their retries on a tracker that is not there."""
        self.in_flight = 0
        self.sock: socket.socket | None = None
        self.connecting_since: int | None = None
        self.connect_at = 0
        self.reader = PacketReader()
        self.outgoing = bytearray()
        self.requests: dict[int, Future] = {}
        self.next_request = 0
        self.streamed = 0
        self.create_timer(POLL_S, self._poll)
        self.create_timer(1.0, lambda: self._status(self.driver.state(), logged=False))

    def _now(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    # --- the connection ---------------------------------------------------------------------------
    def _poll(self) -> None:
        self._offer_services()
        now = self._now()
        if self.sock is None and now >= self.connect_at:
            self._connect(now)
        if self.sock is not None and self.connecting_since is not None:
            self._connecting(now)
        if self.sock is not None and self.connecting_since is None:
            self._read(now)
            self._flush()
        self._perform(self.driver.tick(now))

    def _offer_services(self) -> None:
        if self.driver.ready and not self.offered:
            self.offered = [
                self.create_service(Trigger, TRACKER_MEASURE, self._measure, callback_group=self.group),
                self.create_service(SetBool, TRACKER_CONTINUOUS, self._continuous, callback_group=self.group),
            ]
        elif not self.driver.ready and self.offered and not self.in_flight:  # each request answered first
            for service in self.offered:
                self.destroy_service(service)
            self.offered = []

    def _connect(self, now: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setblocking(False)
        code = self.sock.connect_ex(self.address)
        if code not in (0, errno.EINPROGRESS):
            self._lost(f"cannot connect to {self.address[0]}:{self.address[1]} ({errno.errorcode.get(code, code)})")
            return
        self.connecting_since = now

    def _connecting(self, now: int) -> None:
        assert self.sock is not None and self.connecting_since is not None
        _, writable, _ = select.select([], [self.sock], [], 0)
        if not writable:
            if now - self.connecting_since > self.connect_timeout_ns:
                self._lost(f"no connection to {self.address[0]}:{self.address[1]} within "
                           f"{self.connect_timeout_ns / NS_PER_S:g} s (connect timed out)")  # fmt: skip
            return
        code = self.sock.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR)
        if code:
            self._lost(f"cannot connect to {self.address[0]}:{self.address[1]} ({errno.errorcode.get(code, code)})")
            return
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.connecting_since, self.reader, self.outgoing = None, PacketReader(), bytearray()
        self._perform(self.driver.connected(now))

    def _read(self, now: int) -> None:
        assert self.sock is not None
        try:
            data = self.sock.recv(1 << 20)
        except BlockingIOError:
            return
        except OSError as error:
            self._lost(f"the connection failed ({error.strerror})")
            return
        if not data:
            self._lost("the tracker closed the connection")
            return
        try:
            for raw in self.reader.feed(data):
                self._perform(self.driver.packet(now, decode(raw)))
        except TpiError as error:
            self._perform(self.driver.broken(str(error)))

    def _flush(self) -> None:
        if self.sock is None or not self.outgoing:
            return
        try:
            sent = self.sock.send(self.outgoing)
        except BlockingIOError:
            return
        except OSError as error:
            self._lost(f"the connection failed ({error.strerror})")
            return
        del self.outgoing[:sent]

    def _lost(self, reason: str) -> None:
        self._close()
        self._perform(self.driver.lost_connection(reason))

    def _close(self) -> None:
        if self.sock is not None:
            self.sock.close()
        self.sock, self.connecting_since = None, None

    # --- what the driver decides -------------------------------------------------------------------
    def _perform(self, actions: list[Action]) -> None:
        for action in actions:
            match action:
                case SendPacket(packet=packet):
                    self.outgoing += encode(packet)
                    self._flush()
                case Reconnect(after_s=after_s):
                    self._close()
                    self.connect_at = self._now() + round(after_s * NS_PER_S)
                case MeasureAnswer(request=request) | ContinuousAnswer(request=request):
                    future = self.requests.pop(request, None)
                    if future is not None and not future.done():
                        future.set_result((action.success, action.message))
                case Reading():
                    self._publish_reading(action)
                case Batch(stamps_ns=stamps, p=p):
                    offsets = (stamps - stamps[0]) / NS_PER_S
                    self.stream_pub.publish(stream_cloud(int(stamps[0]), offsets, p, TRACKER_FRAME))
                    self.streamed += len(stamps)
                case Status():
                    self._status(action)
                case _:
                    assert_never(action)

    def _status(self, status: Status, logged: bool = True) -> None:
        driver = self.driver
        published = TrackerStatus(status.level, status.message, driver.readings, driver.lost, self.streamed,
                                  driver.dropped, self.instrument)  # fmt: skip
        self.status_pub.publish(diagnostic(self, "laser_tracker", published.report()))
        if logged and status.level != Level.OK:
            log_line(self, status.level, status.message)

    def _publish_reading(self, reading: Reading) -> None:
        point = PointStamped()
        point.header.stamp = to_stamp(reading.stamp_ns)
        point.header.frame_id = TRACKER_FRAME
        point.point.x, point.point.y, point.point.z = (float(c) for c in reading.p)
        self.point_pub.publish(point)
        self.covariance_pub.publish(stated_covariance(point, reading.covariance))

    # --- requests ----------------------------------------------------------------------------------
    async def _ask(self, actions: Callable[[int], list[Action]]) -> tuple[bool, str]:
        request = self.next_request
        self.next_request += 1
        future = Future(executor=self.executor)
        self.requests[request] = future
        self.in_flight += 1
        try:
            self._perform(actions(request))
            result: tuple[bool, str] = await future
        finally:
            self.in_flight -= 1
        return result

    async def _measure(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success, response.message = await self._ask(lambda r: self.driver.measure(self._now(), r))
        return response

    async def _continuous(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        on = bool(request.data)
        response.success, response.message = await self._ask(lambda r: self.driver.continuous(self._now(), r, on))
        return response

    def close(self) -> None:
        self._close()


def main(args: list[str] | None = None) -> int:
    return run(LeicaTracker, args)


if __name__ == "__main__":
    raise SystemExit(main())
