"""leica_tracker's decisions, free of sockets and ROS: the emScon TPI session of the tracker driver contract
(msg_docs/tracker_driver.md); events in (connected, a packet, a request, a tick, the connection lost),
actions out (send a packet, answer a request, publish a reading or a batch, a status, reconnect).

It assumes no order the header leaves open: a stationary result before or after StartMeasurement's reply,
either result type, status changes and errors at any time (an error is a command's only when their numbers
match), and every failure the header allows (a reply not OK, an ErrorResponseT, a result not OK). One
command is sent at a time, each answered before the next (the TPI's command queue is off by default).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from scara_cpa_ros.emscon.coordinates import TrackerUnits, covariance_of
from scara_cpa_ros.emscon.packets import (
    Command,
    CommandPacket,
    CommandReply,
    ErrorResponse,
    HumidityUnit,
    MeasMode,
    MeasurementStatus,
    MultiResult,
    Packet,
    PressureUnit,
    ResultStatus,
    SingleResult,
    StatisticMode,
    StatusChange,
    SystemParameter,
    SystemStatusChange,
    TemperatureUnit,
)
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.status import Level

COMMAND_TIMEOUT_NS = 5 * NS_PER_S
"""A command unanswered this long: the connection is given up (and made again)."""
BACKOFF_S = (0.5, 1.0, 2.0, 4.0, 8.0)
"""Waits before each try to connect again; the last repeats."""


_START = CommandPacket(Command.START_MEASUREMENT)
_STOP = CommandPacket(Command.STOP_MEASUREMENT)
_STATIONARY = CommandPacket(Command.SET_MEASUREMENT_MODE, (int(MeasMode.STATIONARY),))
_CONTINUOUS = CommandPacket(Command.SET_MEASUREMENT_MODE, (int(MeasMode.CONTINUOUS_TIME),))


@dataclass(frozen=True)
class DriverSettings:
    units: TrackerUnits = field(default_factory=TrackerUnits)
    measurement_time_ms: int = 500
    continuous_separation_ms: int = 1
    packet_rate: int = 10
    reflector: int = -1
    """The tracker's internal reflector id to set (-1: the tracker's current one)."""
    initialize: bool = False


@dataclass(frozen=True)
class SendPacket:
    packet: CommandPacket


@dataclass(frozen=True)
class Reconnect:
    """Close the connection (if open) and connect again after `after_s`."""

    after_s: float
    reason: str


@dataclass(frozen=True)
class MeasureAnswer:
    request: int
    success: bool
    message: str


@dataclass(frozen=True)
class ContinuousAnswer:
    request: int
    success: bool
    message: str


@dataclass(frozen=True)
class Reading:
    """A stationary reading: stamp (ROS clock, ns), position (3,) and covariance (3, 3), metres, tracker frame."""

    stamp_ns: int
    p: np.ndarray
    covariance: np.ndarray


@dataclass(frozen=True)
class Batch:
    """Continuous readings: stamps (n,) on the tracker's clock moved by one offset a connection, positions (n, 3)."""

    stamps_ns: np.ndarray
    p: np.ndarray


@dataclass(frozen=True)
class Status:
    level: Level
    message: str


Action = SendPacket | Reconnect | MeasureAnswer | ContinuousAnswer | Reading | Batch | Status


@dataclass
class _Measurement:
    request: int
    stamp_ns: int
    replied: bool = False
    result: Reading | None = None


class TpiDriver:
    """One tracker, over connections made and lost."""

    def __init__(self, settings: DriverSettings) -> None:
        self.settings = settings
        self.ready = False
        self._queue: deque[tuple[CommandPacket, int | None]] = deque()
        """Commands to send, each with the request it serves (None: the set-up's)."""
        self._sent: tuple[CommandPacket, int | None, int] | None = None
        """The command awaiting its reply: it, its request, when it was sent."""
        self._measurement: _Measurement | None = None
        self._continuous = False
        self._clock_ns: int | None = None
        """The ROS clock minus the tracker's, fixed at the connection's first continuous packet."""
        self._tries = 0
        self.readings = 0
        self.lost = 0
        self.dropped = 0
        """Continuous records whose status was not OK."""

    # --- the connection --------------------------------------------------------------------------
    def connected(self, now_ns: int) -> list[Action]:
        """The TCP connection is up: the set-up, one command after the other."""
        s = self.settings
        units = s.units
        setup = [CommandPacket(Command.INITIALIZE)] if s.initialize else []
        setup += [
            CommandPacket(Command.SET_UNITS, (int(units.length), int(units.angle), int(TemperatureUnit.CELSIUS),
                                              int(PressureUnit.MBAR), int(HumidityUnit.RH))),
            CommandPacket(Command.SET_COORDINATE_SYSTEM_TYPE, (int(units.system),)),
            CommandPacket(Command.SET_STATISTIC_MODE, (int(StatisticMode.EXTENDED), int(StatisticMode.EXTENDED))),
            CommandPacket(Command.SET_MEASUREMENT_MODE, (int(MeasMode.STATIONARY),)),
            CommandPacket(Command.SET_STATIONARY_MODE_PARAMS, (s.measurement_time_ms, 0)),
            CommandPacket(Command.SET_CONTINUOUS_TIME_MODE_PARAMS, (s.continuous_separation_ms, 0, 0, 0)),
            CommandPacket(Command.SET_LONG_SYSTEM_PARAMETER, (SystemParameter.TCP_DATA_PACKET_RATE, s.packet_rate)),
        ]  # fmt: skip
        if s.reflector >= 0:
            setup.append(CommandPacket(Command.SET_REFLECTOR, (s.reflector,)))
        self.ready, self._continuous, self._clock_ns, self._sent = False, False, None, None
        self._queue = deque((command, None) for command in setup)
        return [Status(Level.OK, "connected: setting the tracker up"), *self._send_next(now_ns)]

    def lost_connection(self, reason: str) -> list[Action]:
        """The connection failed, or was refused, or closed: every request pending fails; try again later."""
        out = self._fail_all(f"the tracker's connection was lost: {reason}")
        self.ready, self._sent, self._queue = False, None, deque()
        wait = BACKOFF_S[min(self._tries, len(BACKOFF_S) - 1)]
        self._tries += 1
        return [*out, Status(Level.ERROR, f"tracker connection: {reason}; connecting again in {wait:g} s"),
                Reconnect(wait, reason)]  # fmt: skip

    def _fail_all(self, why: str) -> list[Action]:
        out: list[Action] = []
        if self._measurement is not None:
            out.append(MeasureAnswer(self._measurement.request, False, why))
            self._measurement = None
            self.lost += 1
        for _, request in self._queue:
            if request is not None and request < 0:
                out.append(ContinuousAnswer(-request - 1, False, why))
        if self._sent is not None and self._sent[1] is not None and self._sent[1] < 0:
            out.append(ContinuousAnswer(-self._sent[1] - 1, False, why))
        return out

    def broken(self, reason: str) -> list[Action]:
        """Bytes that are no packet (a TpiError): the stream cannot be read on; one ERROR and a reconnect."""
        return self.lost_connection(f"unreadable bytes from the tracker: {reason}")

    def state(self) -> Status:
        """What the driver is doing, said again every second (a campaign starts once it says `ready`)."""
        if self.ready:
            return Status(Level.OK, f"ready: {self.readings} readings, {self.lost} lost")
        return Status(Level.WARN, "not ready: connecting to the tracker and setting it up")

    # --- commands ----------------------------------------------------------------------------------
    def _send_next(self, now_ns: int) -> list[Action]:
        if self._sent is not None or not self._queue:
            if self._sent is None and not self.ready and not self._queue:
                self.ready, self._tries = True, 0
                return [Status(Level.OK, "ready: units, coordinate system and modes set")]
            return []
        command, request = self._queue.popleft()
        self._sent = (command, request, now_ns)
        return [SendPacket(command)]

    def tick(self, now_ns: int) -> list[Action]:
        if self._sent is not None and now_ns - self._sent[2] > COMMAND_TIMEOUT_NS:
            name = Command(self._sent[0].command).name
            return self.lost_connection(f"no reply to {name} within {COMMAND_TIMEOUT_NS / NS_PER_S:g} s")
        return []

    # --- requests ------------------------------------------------------------------------------------
    def measure(self, now_ns: int, request: int) -> list[Action]:
        """A /laser_tracker/measure request: a stationary measurement (out of the continuous mode, if it is on,
        and back into it after)."""
        if not self.ready:
            return [MeasureAnswer(request, False, "the tracker is not connected and set up yet: measure again")]
        if self._measurement is not None:
            return [MeasureAnswer(request, False, "a measurement is under way: measure again once it is answered")]
        self._measurement = _Measurement(request, now_ns + self.settings.measurement_time_ms * 500_000)
        if self._continuous:
            # The tracker measures stationary points out of its continuous mode only: the stream stops for the
            # measurement and starts again after it (the mode stays as it was asked for).
            self._queue += [(_STOP, None), (_STATIONARY, None), (_START, request), (_CONTINUOUS, None), (_START, None)]
        else:
            self._queue.append((_START, request))
        return self._send_next(now_ns)

    def continuous(self, now_ns: int, request: int, on: bool) -> list[Action]:
        """A /laser_tracker/continuous request; answered once the tracker has done it."""
        if not self.ready:
            return [ContinuousAnswer(request, False, "the tracker is not connected and set up yet")]
        if on == self._continuous:
            return [ContinuousAnswer(request, True, f"continuous mode {'on' if on else 'off'} already")]
        tag = -request - 1  # a continuous request, told from a measurement's by its sign
        if on:
            self._queue += [(_CONTINUOUS, None), (_START, tag)]
        else:
            self._queue += [(_STOP, None), (_STATIONARY, tag)]
        self._continuous = on
        return self._send_next(now_ns)

    # --- packets ---------------------------------------------------------------------------------------
    def packet(self, now_ns: int, packet: Packet | None) -> list[Action]:
        match packet:
            case CommandReply():
                return self._reply(now_ns, packet.command, packet.status)
            case ErrorResponse(status=ResultStatus.MULTI_CONNECTIONS_NOT_ALLOWED):
                return self.lost_connection("the server refuses a second client (ES_RS_MultiConnectionsNotAllowed): "
                                            "close the other program connected to it")  # fmt: skip
            case ErrorResponse(command=command, status=status):
                if self._sent is not None and command == self._sent[0].command:
                    return self._reply(now_ns, command, status)
                return [Status(Level.WARN, f"tracker error {_status_name(status)} (command {_command_name(command)}, "
                                           "none pending of that number): noted")]  # fmt: skip
            case StatusChange(change=change):
                return [Status(Level.OK, f"tracker status: {_change_name(change)}")]
            case SingleResult():
                return self._single(packet)
            case MultiResult():
                return self._multi(now_ns, packet)
        return []  # a valid packet of a type not used (a probe's, a nivel's)

    def _reply(self, now_ns: int, command: int, status: int) -> list[Action]:
        if self._sent is None or command != self._sent[0].command:
            return [Status(Level.WARN, f"a reply to {_command_name(command)}, which is not pending: set aside")]
        _, request, _ = self._sent
        self._sent = None
        ok = status == ResultStatus.ALL_OK
        why = f"{_command_name(command)} answered {_status_name(status)}"
        out: list[Action] = []
        if request is None and not ok and not self.ready:
            return self.lost_connection(f"the set-up failed: {why}")
        if request is not None and request < 0:
            out.append(ContinuousAnswer(-request - 1, ok, "continuous mode switched" if ok else why))
            if not ok:
                self._continuous = not self._continuous
        elif request is not None and self._measurement is not None:
            if not ok:
                self._measurement = None
                self.lost += 1
                out += [MeasureAnswer(request, False, f"no reading: {why}; measure again"), Status(Level.WARN, why)]
            else:
                self._measurement.replied = True
                out += self._finish()
        elif not ok:
            out.append(Status(Level.WARN, why))
        return out + self._send_next(now_ns)

    def _single(self, result: SingleResult) -> list[Action]:
        m = self._measurement
        if m is None:
            return [Status(Level.WARN, "a stationary result no measurement asked for: set aside")]
        if result.status != ResultStatus.ALL_OK:
            self._measurement = None
            self.lost += 1
            why = f"the measurement's result is {_status_name(result.status)}"
            return [MeasureAnswer(m.request, False, f"no reading: {why}; measure again"), Status(Level.WARN, why)]
        units = self.settings.units
        values = np.array(result.values)
        covar = None if result.covariance is None else np.array(result.covariance)
        covariance = covariance_of(np.array(result.std), covar)
        p = units.to_metres(values)[0]
        m.result = Reading(m.stamp_ns, p, units.covariance_to_metres(values, covariance)[0])
        return self._finish()

    def _finish(self) -> list[Action]:
        """A measurement with both its reply and its result: its reading, then its answer."""
        m = self._measurement
        if m is None or not m.replied or m.result is None:
            return []
        self._measurement = None
        if not np.all(np.isfinite(m.result.p)):
            self.lost += 1
            return [MeasureAnswer(m.request, False, "no reading: the tracker's values are not finite")]
        self.readings += 1
        return [m.result, MeasureAnswer(m.request, True, f"measured stamp_ns={m.stamp_ns}"),
                Status(Level.OK, f"reading {self.readings}")]  # fmt: skip

    def _multi(self, now_ns: int, result: MultiResult) -> list[Action]:
        if not self._continuous:
            outside = f"{len(result.values)} continuous readings out of the continuous mode: set aside"
            return [Status(Level.WARN, outside)]
        good = (result.record_status == MeasurementStatus.ALL_OK) & np.all(np.isfinite(result.values), axis=1)
        out: list[Action] = []
        if not good.all():
            bad = int(np.count_nonzero(~good))
            self.dropped += bad
            out.append(Status(Level.WARN, f"{bad} continuous readings dropped: their status is not OK "
                                          f"({self.dropped} so far)"))  # fmt: skip
        if not good.any():
            return out
        tracker_ns = result.times[:, 0] * NS_PER_S + result.times[:, 1] * 1000
        if self._clock_ns is None:
            self._clock_ns = int(now_ns - tracker_ns[good][-1])  # its newest record: the least delayed
        stamps = tracker_ns[good] + self._clock_ns
        return [*out, Batch(stamps.astype(np.int64), self.settings.units.to_metres(result.values[good]))]


def _command_name(command: int) -> str:
    try:
        return f"ES_C_{Command(command).name}"
    except ValueError:
        return f"command {command}"


def _status_name(status: int) -> str:
    try:
        return ResultStatus(status).name
    except ValueError:
        return f"status {status}"


def _change_name(change: int) -> str:
    try:
        return SystemStatusChange(change).name
    except ValueError:
        return f"change {change}"
