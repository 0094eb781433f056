"""emscon_sim's decisions, free of sockets and ROS: what an emScon server answers to each command, and the
result packets of a simulated tracker's measurements; events in, actions out.

It honours units, the coordinate system type (RHR and SCW), the measurement mode (stationary, continuous
time), the statistic mode (standard or extended results) and the continuous packet rate, and refuses what it
does not implement with ES_RS_NotImplemented. Like a real tracker it sends status changes after a Set
command, an error of command ES_C_Unknown after Initialize, a stationary result before or after
StartMeasurement's reply, and fails a measurement in each of the three ways the header allows (a reply not
OK, an ErrorResponseT, a result whose status is not OK).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from scara_cpa_ros.emscon.coordinates import SUPPORTED, TrackerUnits
from scara_cpa_ros.emscon.packets import (
    ANGLE_RAD,
    COMMAND_PARAMETERS,
    LENGTH_M,
    AngleUnit,
    Command,
    CommandPacket,
    CommandReply,
    CoordinateSystemType,
    ErrorResponse,
    HumidityUnit,
    LengthUnit,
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
from scara_cpa_ros.sim.instruments import TrackerNoise

ENVIRONMENT = (20.0, 1013.25, 45.0)
"""The simulated room: deg C, mbar, % relative humidity (sent in the units set)."""
_STATUS_OF = {
    Command.SET_UNITS: SystemStatusChange.UNITS_CHANGED,
    Command.SET_COORDINATE_SYSTEM_TYPE: SystemStatusChange.COORDINATE_SYSTEM_TYPE_CHANGED,
    Command.SET_MEASUREMENT_MODE: SystemStatusChange.MEASUREMENT_MODE_CHANGED,
    Command.SET_STATIONARY_MODE_PARAMS: SystemStatusChange.STATIONARY_MODE_PARAMS_CHANGED,
    Command.SET_CONTINUOUS_TIME_MODE_PARAMS: SystemStatusChange.CONTINUOUS_TIME_MODE_PARAMS_CHANGED,
    Command.SET_STATISTIC_MODE: SystemStatusChange.STATISTIC_MODE_CHANGED,
    Command.SET_REFLECTOR: SystemStatusChange.REFLECTOR_CHANGED,
}
"""The status change a successful Set command is followed by."""
MEASUREMENT_FAILED = ResultStatus.SYSTEM_NOT_READY_FOR_MEASUREMENT


@dataclass(frozen=True)
class Send:
    packet: Packet


@dataclass(frozen=True)
class Measure:
    """A stationary measurement under way: its reading is of the target at `instant_ns` (robot clock), due
    at `done_ns`; the node calls `measured` then."""

    instant_ns: int
    done_ns: int


@dataclass(frozen=True)
class Stream:
    """The continuous time mode started (on) or stopped: the node calls `stream` at the packet rate."""

    on: bool
    separation_ns: int = 0


Action = Send | Measure | Stream


@dataclass
class _Settings:
    units: TrackerUnits = field(default_factory=TrackerUnits)
    mode: MeasMode = MeasMode.STATIONARY
    measurement_time_ms: int = 500
    separation_ms: int = 1
    statistic: tuple[StatisticMode, StatisticMode] = (StatisticMode.STANDARD, StatisticMode.STANDARD)
    packet_rate: int = 10


class TpiServer:
    """One client's session with the simulated tracker."""

    def __init__(self, noise: TrackerNoise, rng: np.random.Generator, failure_probability: float = 0.0,
                 clock_offset_ns: int = 0, reseat_radius_m: float = 1e-3) -> None:  # fmt: skip
        """`clock_offset_ns`: the tracker's clock minus the robot's; its lTime1, lTime2 are its seconds and
        microseconds. A stationary measurement within `reseat_radius_m` of the one before is of the target taken
        out of its nest and put back (a plan's repeats): it carries the re-seating error, as tracker_sim's."""
        self.noise, self.rng, self.failure_probability = noise, rng, failure_probability
        self.clock_offset_ns, self.reseat_radius_m = clock_offset_ns, reseat_radius_m
        self._last_measured: np.ndarray | None = None
        self.settings = _Settings()
        self._pending: tuple[bool, int] | None = None
        """A stationary measurement under way: whether its reply went before it, and the command's number."""
        self.streaming = False

    # --- commands --------------------------------------------------------------------------------
    def command(self, now_ns: int, packet: CommandPacket) -> list[Action]:
        try:
            command = Command(packet.command)
        except ValueError:
            return [Send(ErrorResponse(packet.command, ResultStatus.NOT_IMPLEMENTED))]
        expected = len(COMMAND_PARAMETERS[command][1])
        if len(packet.parameters) != expected:
            return [self._reply(command, ResultStatus.WRONG_PARAMETER)]
        handler = {
            Command.SET_UNITS: self._set_units,
            Command.SET_COORDINATE_SYSTEM_TYPE: self._set_system,
            Command.SET_MEASUREMENT_MODE: self._set_mode,
            Command.SET_STATIONARY_MODE_PARAMS: self._set_stationary,
            Command.SET_CONTINUOUS_TIME_MODE_PARAMS: self._set_continuous,
            Command.SET_STATISTIC_MODE: self._set_statistic,
            Command.SET_REFLECTOR: lambda _: ResultStatus.ALL_OK,  # any reflector: the simulation has one
            Command.SET_LONG_SYSTEM_PARAMETER: self._set_parameter,
        }.get(command)
        if handler is not None:
            status = handler(packet.parameters)
            ok = status == ResultStatus.ALL_OK and command in _STATUS_OF
            return [self._reply(command, status), *([Send(StatusChange(_STATUS_OF[command]))] if ok else [])]
        if command == Command.INITIALIZE:
            # Some AT401s follow Initialize with an error tied to no command.
            return [self._reply(command, ResultStatus.ALL_OK),
                    Send(ErrorResponse(Command.UNKNOWN, ResultStatus.WARMED_UP_STATE_REACHED))]  # fmt: skip
        if command == Command.START_MEASUREMENT:
            return self._start(now_ns)
        if command == Command.STOP_MEASUREMENT:
            # The readings taken up to the stop go before its reply, as a tracker empties its buffer.
            stopped = [Stream(False)] if self.streaming else []
            self.streaming = False
            return [*stopped, self._reply(command, ResultStatus.ALL_OK)]
        return [self._reply(command, ResultStatus.NOT_IMPLEMENTED)]

    @staticmethod
    def _reply(command: Command, status: ResultStatus) -> Send:
        return Send(CommandReply(int(command), int(status)))

    def _set_units(self, p: tuple[int, ...]) -> ResultStatus:
        for k, (value, kind) in enumerate(zip(p, (LengthUnit, AngleUnit, TemperatureUnit, PressureUnit, HumidityUnit),
                                              strict=True)):  # fmt: skip
            if value not in kind._value2member_map_:
                return ResultStatus(ResultStatus.WRONG_PARAMETER_1 + k)
        if p[2] != TemperatureUnit.CELSIUS or p[3] != PressureUnit.MBAR:
            return ResultStatus.NOT_IMPLEMENTED  # the environment is sent in deg C and mbar only
        self.settings.units = replace(self.settings.units, length=LengthUnit(p[0]), angle=AngleUnit(p[1]))
        return ResultStatus.ALL_OK

    def _set_system(self, p: tuple[int, ...]) -> ResultStatus:
        if p[0] not in CoordinateSystemType._value2member_map_:
            return ResultStatus.WRONG_PARAMETER_1
        if p[0] not in SUPPORTED:
            return ResultStatus.NOT_IMPLEMENTED
        self.settings.units = replace(self.settings.units, system=CoordinateSystemType(p[0]))
        return ResultStatus.ALL_OK

    def _set_mode(self, p: tuple[int, ...]) -> ResultStatus:
        if p[0] not in MeasMode._value2member_map_:
            return ResultStatus.NOT_IMPLEMENTED  # grid, sphere centre, 6D ...: not simulated
        self.settings.mode = MeasMode(p[0])
        return ResultStatus.ALL_OK

    def _set_stationary(self, p: tuple[int, ...]) -> ResultStatus:
        if not 1 <= p[0] <= 60_000:
            return ResultStatus.WRONG_PARAMETER_1
        self.settings.measurement_time_ms = p[0]
        return ResultStatus.ALL_OK

    def _set_continuous(self, p: tuple[int, ...]) -> ResultStatus:
        if not 1 <= p[0] <= 60_000:
            return ResultStatus.WRONG_PARAMETER_1
        if p[1] != 0 or p[2]:
            return ResultStatus.NOT_IMPLEMENTED  # a count of points, a region: not simulated
        self.settings.separation_ms = p[0]
        return ResultStatus.ALL_OK

    def _set_statistic(self, p: tuple[int, ...]) -> ResultStatus:
        for k, value in enumerate(p):
            if value not in StatisticMode._value2member_map_:
                return ResultStatus(ResultStatus.WRONG_PARAMETER_1 + k)
        self.settings.statistic = (StatisticMode(p[0]), StatisticMode(p[1]))
        return ResultStatus.ALL_OK

    def _set_parameter(self, p: tuple[int, ...]) -> ResultStatus:
        if p[0] != SystemParameter.TCP_DATA_PACKET_RATE:
            return ResultStatus.NOT_IMPLEMENTED
        if not 3 <= p[1] <= 10:
            return ResultStatus.WRONG_PARAMETER_2
        self.settings.packet_rate = p[1]
        return ResultStatus.ALL_OK

    # --- measurements ----------------------------------------------------------------------------
    def _start(self, now_ns: int) -> list[Action]:
        command = Command.START_MEASUREMENT
        if self.settings.mode == MeasMode.CONTINUOUS_TIME:
            if self.streaming:
                return [self._reply(command, ResultStatus.SERVER_BUSY)]
            self.streaming = True
            return [self._reply(command, ResultStatus.ALL_OK), Stream(True, self.settings.separation_ms * 1_000_000)]
        if self._pending is not None:
            return [self._reply(command, ResultStatus.SERVER_BUSY)]
        if self.rng.random() < self.failure_probability:
            way = int(self.rng.integers(3))  # the header's three ways a measurement fails
            if way == 0:
                return [self._reply(command, MEASUREMENT_FAILED)]
            if way == 1:
                return [Send(ErrorResponse(int(command), int(MEASUREMENT_FAILED)))]
            self._pending = (True, -1)
            return [self._reply(command, ResultStatus.ALL_OK), Measure(now_ns, now_ns)]
        duration_ns = self.settings.measurement_time_ms * 1_000_000
        reply_first = bool(self.rng.random() < 0.5)
        self._pending = (reply_first, int(command))
        measure = Measure(now_ns + duration_ns // 2, now_ns + duration_ns)
        return [self._reply(command, ResultStatus.ALL_OK), measure] if reply_first else [measure]

    def measured(self, p_true: np.ndarray | None) -> list[Action]:
        """The stationary measurement's result, of the target's true position (None: not in view); then its
        reply, if it did not go first."""
        if self._pending is None:
            return []
        reply_first, command = self._pending
        self._pending = None
        extended = self.settings.statistic[0] == StatisticMode.EXTENDED
        if p_true is None or command < 0:
            result = self._single(np.zeros(3), MEASUREMENT_FAILED, extended)
        else:
            truth = np.asarray(p_true, dtype=float)
            last, self._last_measured = self._last_measured, truth
            reseated = last is not None and float(np.linalg.norm(truth - last)) < self.reseat_radius_m
            result = self._single(truth, ResultStatus.ALL_OK, extended, reseated)
        return [Send(result), *([] if reply_first else [self._reply(Command.START_MEASUREMENT, ResultStatus.ALL_OK)])]

    def _in_units(self, p_true: np.ndarray, reseated: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Readings of true positions (n, 3), m (of a re-seated target: one stationary reading): their values,
        stds (n, 3) and covariances 12, 13, 23 (n, 3) in the units and coordinate system type set."""
        p = self.noise.measure(p_true, np.full(len(p_true), reseated), self.rng)
        units = self.settings.units
        values = units.from_metres(p)
        if units.system == CoordinateSystemType.RHR:
            scale = 1.0 / LENGTH_M[units.length]
            covariance = self.noise.covariance(p) * scale**2
        else:  # Hz, V, d: the noise model's own coordinates, independent
            r = np.linalg.norm(p, axis=1)
            angle = self.noise.angle_std_rad / ANGLE_RAD[units.angle]
            distance = (self.noise.range_std_m + self.noise.range_std_per_m * r) / LENGTH_M[units.length]
            stds = np.column_stack([np.full(len(p), angle), np.full(len(p), angle), distance])
            covariance = np.einsum("ni,ij->nij", stds**2, np.eye(3))
        std = np.sqrt(np.einsum("nii->ni", covariance))
        return values, std, covariance[:, [0, 0, 1], [1, 2, 2]]

    def _single(self, p_true: np.ndarray, status: ResultStatus, extended: bool, reseated: bool = False) -> SingleResult:
        ok = status == ResultStatus.ALL_OK
        zero = (0.0, 0.0, 0.0)
        values, std, covar = (
            (_triple(a[0]) for a in self._in_units(p_true[None, :], reseated)) if ok else (zero, zero, zero)
        )
        total = float(np.sqrt(np.sum(np.square(std))))
        c = covar if extended else None
        return SingleResult(int(status), int(MeasMode.STATIONARY), False, values, std, total, std, total, *ENVIRONMENT,
                            covariance=c, apriori_covariance=c)  # fmt: skip

    def stream(self, instants_ns: np.ndarray, p_true: np.ndarray, broken: bool = False) -> list[Action]:
        """A continuous packet of readings at the robot-clock instants (n,) of the true positions (n, 3) (those
        taken before a stop too); a broken beam adds one record of ES_MS_PrismError."""
        if not (len(instants_ns) or broken):
            return []
        values, std, covar = self._in_units(np.asarray(p_true, dtype=float).reshape(-1, 3))
        status = np.zeros(len(values), dtype=np.int32)
        tracker_ns = np.asarray(instants_ns, dtype=np.int64) + self.clock_offset_ns
        if broken:
            last = tracker_ns[-1] if len(tracker_ns) else 0
            tracker_ns, values = np.r_[tracker_ns, last + 1000], np.vstack([values, np.zeros((1, 3))])
            std, covar = np.vstack([std, np.zeros((1, 3))]), np.vstack([covar, np.zeros((1, 3))])
            status = np.r_[status, np.int32(MeasurementStatus.PRISM_ERROR)]
        times = np.column_stack([tracker_ns // 1_000_000_000, (tracker_ns % 1_000_000_000) // 1000])
        extended = self.settings.statistic[1] == StatisticMode.EXTENDED
        apriori = np.column_stack([std, np.linalg.norm(std, axis=1), covar]) if extended else None
        return [Send(MultiResult(int(ResultStatus.ALL_OK), int(MeasMode.CONTINUOUS_TIME), False, *ENVIRONMENT,
                                 status, times, values, apriori))]  # fmt: skip


def _triple(a: np.ndarray) -> tuple[float, float, float]:
    return float(a[0]), float(a[1]), float(a[2])
