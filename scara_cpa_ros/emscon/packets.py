"""emScon TPI packets: the header's enums we use, each packet's layout, one encoder and one decoder.

Facts from Leica's ES_C_API_Def.h and Enum.h (TPI 3.6): little-endian, structs packed to 4 bytes, `long`,
`int`, `ES_BOOL` and every enum 32-bit, `double` 64-bit. Every packet starts with PacketHeaderT
(lPacketSize, the whole packet's bytes; type, an ES_DataType). The layouts are checked against a table made
from the header's own structs (test/data/emscon_layouts.json, tools/emscon_layouts.py).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from scara_cpa_ros.errors import TpiError

API_VERSION = (3, 6)
"""ES_API_MAJOR_VERSION, ES_API_MINOR_VERSION of the header the layouts come from."""
HEADER_SIZE = 8
"""PacketHeaderT."""
MAX_PACKET_SIZE = 1 << 20
"""A packet larger than this is no tracker's (a continuous packet of 10 000 MeasValue2T is 0.9 MiB)."""
MAX_RESULTS = (MAX_PACKET_SIZE - 48) // 36
"""The most records a MultiMeasResult(2)T may say it holds."""


class DataType(IntEnum):
    """ES_DataType."""

    COMMAND = 0
    ERROR = 1
    SINGLE_MEAS_RESULT = 2
    MULTI_MEAS_RESULT = 3
    STATIONARY_PROBE_MEAS_RESULT = 4
    CONTINUOUS_PROBE_MEAS_RESULT = 5
    NIVEL_RESULT = 6
    REFLECTOR_POS_RESULT = 7
    SYSTEM_STATUS_CHANGE = 8
    SINGLE_MEAS_RESULT_2 = 9
    MULTI_MEAS_RESULT_2 = 10
    PROBE_POS_RESULT = 11


class Command(IntEnum):
    """ES_Command: the commands this driver sends, and ES_C_Unknown (an error not tied to one)."""

    GET_SYSTEM_STATUS = 1
    SET_UNITS = 5
    INITIALIZE = 7
    SET_MEASUREMENT_MODE = 24
    SET_COORDINATE_SYSTEM_TYPE = 26
    SET_STATIONARY_MODE_PARAMS = 28
    SET_CONTINUOUS_TIME_MODE_PARAMS = 30
    SET_REFLECTOR = 40
    START_MEASUREMENT = 49
    STOP_MEASUREMENT = 52
    UNKNOWN = 64
    SET_STATISTIC_MODE = 80
    SET_LONG_SYSTEM_PARAMETER = 120


class ResultStatus(IntEnum):
    """ES_ResultStatus."""

    ALL_OK = 0
    SERVER_BUSY = 1
    NOT_IMPLEMENTED = 2
    WRONG_PARAMETER = 3
    WRONG_PARAMETER_1 = 4
    WRONG_PARAMETER_2 = 5
    WRONG_PARAMETER_3 = 6
    WRONG_PARAMETER_4 = 7
    WRONG_PARAMETER_5 = 8
    WRONG_PARAMETER_6 = 9
    WRONG_PARAMETER_7 = 10
    PARAMETER_1_OUT_OF_RANGE_OK = 11
    PARAMETER_1_OUT_OF_RANGE_NOK = 12
    SENSOR_NOT_LEVELED = 10010
    MULTI_CONNECTIONS_NOT_ALLOWED = 10011
    SENSOR_NOT_WARMED_UP = 10012
    SENSOR_NOT_STABLE = 10013
    SYSTEM_NOT_READY_FOR_MEASUREMENT = 10014
    COMMUNICATION_WITH_SENSOR_FAILED = 10015
    NO_SENSOR_BATTERY = 10016
    COMPENSATOR_NOT_ALLOWED = 10017
    WARMED_UP_STATE_REACHED = 10018
    NOT_LEVELED_FOR_INITIALIZATION = 10019
    ADM_HARDWARE_PROBLEM = 10020
    ATR_HARDWARE_PROBLEM = 10021


class MeasMode(IntEnum):
    """ES_MeasMode: the two this driver uses."""

    STATIONARY = 0
    CONTINUOUS_TIME = 1


class MeasurementStatus(IntEnum):
    """ES_MeasurementStatus, of each record of a continuous packet."""

    ALL_OK = 0
    SPEED_WARNING = 1
    SPEED_EXCEEDED = 2
    PRISM_ERROR = 3
    TRIGGER_TIME_VIOLATION = 4


class SystemStatusChange(IntEnum):
    """ES_SystemStatusChange: those a driver acts on or names; another value is kept as its number."""

    ENVIRONMENT_PARAMS_CHANGED = 2
    UNITS_CHANGED = 6
    REFLECTOR_CHANGED = 7
    COORDINATE_SYSTEM_TYPE_CHANGED = 12
    MEASUREMENT_MODE_CHANGED = 17
    STATIONARY_MODE_PARAMS_CHANGED = 18
    CONTINUOUS_TIME_MODE_PARAMS_CHANGED = 19
    STATISTIC_MODE_CHANGED = 24
    MEAS_STATUS_NOT_READY = 25
    MEAS_STATUS_BUSY = 26
    MEAS_STATUS_READY = 27
    LASER_NOT_STABILIZED = 146
    TP_CONNECTION_CLOSING = 997
    SERVER_CLOSING = 998
    SERVER_STARTED = 999


class StatisticMode(IntEnum):
    STANDARD = 0
    EXTENDED = 1


class LengthUnit(IntEnum):
    METER = 0
    MILLIMETER = 1
    MICRON = 2
    FOOT = 3
    YARD = 4
    INCH = 5


class AngleUnit(IntEnum):
    RADIAN = 0
    DEGREE = 1
    GON = 2


class TemperatureUnit(IntEnum):
    CELSIUS = 0
    FAHRENHEIT = 1


class PressureUnit(IntEnum):
    MBAR = 0
    HPASCAL = 1
    KPASCAL = 2
    MMHG = 3
    PSI = 4
    INH2O = 5
    INHG = 6


class HumidityUnit(IntEnum):
    RH = 0


class CoordinateSystemType(IntEnum):
    """ES_CoordinateSystemType: RHR Cartesian (x, y, z); SCW spherical (horizontal angle clockwise, zenith
    angle, distance); the others are not used."""

    RHR = 0
    LHRX = 1
    LHRY = 2
    LHRZ = 3
    CCW = 4
    CCC = 5
    SCW = 6
    SCC = 7


class SystemParameter(IntEnum):
    TCP_DATA_PACKET_RATE = 400


LENGTH_M = {LengthUnit.METER: 1.0, LengthUnit.MILLIMETER: 1e-3, LengthUnit.MICRON: 1e-6, LengthUnit.FOOT: 0.3048,
            LengthUnit.YARD: 0.9144, LengthUnit.INCH: 0.0254}  # fmt: skip
"""Metres per unit."""
ANGLE_RAD = {AngleUnit.RADIAN: 1.0, AngleUnit.DEGREE: np.pi / 180.0, AngleUnit.GON: np.pi / 200.0}


@dataclass(frozen=True)
class Layout:
    """A struct of the header: its name and its fields in order, each (the header's name, nested ones as
    `outer.inner`; a struct code: `i` a 32-bit integer or enum, `d` a double)."""

    name: str
    fields: tuple[tuple[str, str], ...]

    @property
    def format(self) -> struct.Struct:
        return struct.Struct("<" + "".join(code for _, code in self.fields))

    @property
    def size(self) -> int:
        return self.format.size

    def offsets(self) -> dict[str, int]:
        offsets, at = {}, 0
        for name, code in self.fields:
            offsets[name] = at
            at += struct.calcsize("<" + code)
        return offsets


def _ints(prefix: str, *names: str) -> tuple[tuple[str, str], ...]:
    return tuple((f"{prefix}{name}", "i") for name in names)


def _doubles(*names: str) -> tuple[tuple[str, str], ...]:
    return tuple((name, "d") for name in names)


_HEADER = ("lPacketSize", "type")
COMMAND_CT = Layout("BasicCommandCT", _ints("packetHeader.", *_HEADER) + _ints("", "command"))
COMMAND_RT = Layout("BasicCommandRT", _ints("packetHeader.", *_HEADER) + _ints("", "command", "status"))
ERROR_RESPONSE = Layout("ErrorResponseT", _ints("packetHeader.", *_HEADER) + _ints("", "command", "status"))
STATUS_CHANGE = Layout("SystemStatusChangeT", _ints("packetHeader.", *_HEADER) + _ints("", "systemStatusChange"))
_RESULT_HEAD = _ints("packetInfo.packetHeader.", *_HEADER) + _ints("packetInfo.", "status")
SINGLE_RESULT = Layout("SingleMeasResultT", _RESULT_HEAD + _ints("", "measMode", "bIsTryMode") + _doubles(
    "dVal1", "dVal2", "dVal3", "dStd1", "dStd2", "dStd3", "dStdTotal", "dPointingError1", "dPointingError2",
    "dPointingError3", "dAprioriStd1", "dAprioriStd2", "dAprioriStd3", "dAprioriStdTotal", "dTemperature",
    "dPressure", "dHumidity"))  # fmt: skip
SINGLE_RESULT_2 = Layout("SingleMeasResult2T", _RESULT_HEAD + _ints("", "measMode", "bIsTryMode") + _doubles(
    "dVal1", "dVal2", "dVal3", "dStd1", "dStd2", "dStd3", "dStdTotal", "dCovar12", "dCovar13", "dCovar23",
    "dPointingErrorH", "dPointingErrorV", "dPointingErrorD", "dAprioriStd1", "dAprioriStd2", "dAprioriStd3",
    "dAprioriStdTotal", "dAprioriCovar12", "dAprioriCovar13", "dAprioriCovar23", "dTemperature", "dPressure",
    "dHumidity"))  # fmt: skip
MULTI_HEAD = Layout("MultiMeasResultT", _RESULT_HEAD + _ints("", "lNumberOfResults", "measMode", "bIsTryMode")
                    + _doubles("dTemperature", "dPressure", "dHumidity"))  # fmt: skip
"""The part before `data` (MultiMeasResult2T's is the same); the records follow it."""
MEAS_VALUE = Layout("MeasValueT", _ints("", "status", "lTime1", "lTime2") + _doubles("dVal1", "dVal2", "dVal3"))
MEAS_VALUE_2 = Layout("MeasValue2T", MEAS_VALUE.fields + _doubles(
    "dAprioriStd1", "dAprioriStd2", "dAprioriStd3", "dAprioriStdTotal", "dAprioriCovar12", "dAprioriCovar13",
    "dAprioriCovar23"))  # fmt: skip

COMMAND_PARAMETERS: dict[Command, tuple[str, tuple[str, ...]]] = {
    Command.GET_SYSTEM_STATUS: ("GetSystemStatusCT", ()),
    Command.INITIALIZE: ("InitializeCT", ()),
    Command.START_MEASUREMENT: ("StartMeasurementCT", ()),
    Command.STOP_MEASUREMENT: ("StopMeasurementCT", ()),
    Command.SET_UNITS: ("SetUnitsCT", ("unitsSettings.lenUnitType", "unitsSettings.angUnitType",
                                       "unitsSettings.tempUnitType", "unitsSettings.pressUnitType",
                                       "unitsSettings.humUnitType")),
    Command.SET_MEASUREMENT_MODE: ("SetMeasurementModeCT", ("measMode",)),
    Command.SET_COORDINATE_SYSTEM_TYPE: ("SetCoordinateSystemTypeCT", ("coordSysType",)),
    Command.SET_STATIONARY_MODE_PARAMS: ("SetStationaryModeParamsCT", ("stationaryModeData.lMeasTime",
                                                                       "stationaryModeData.bUseADM")),
    Command.SET_CONTINUOUS_TIME_MODE_PARAMS: ("SetContinuousTimeModeParamsCT", (
        "continuousTimeModeData.lTimeSeparation", "continuousTimeModeData.lNumberOfPoints",
        "continuousTimeModeData.bUseRegion", "continuousTimeModeData.regionType")),
    Command.SET_REFLECTOR: ("SetReflectorCT", ("iInternalReflectorId",)),
    Command.SET_STATISTIC_MODE: ("SetStatisticModeCT", ("stationaryMeasurements", "continuousMeasurements")),
    Command.SET_LONG_SYSTEM_PARAMETER: ("SetLongSystemParamCT", ("systemParam", "lParameter")),
}  # fmt: skip
"""Each command's CT struct: BasicCommandCT (as its packetInfo) then its 32-bit parameters."""


def command_layout(command: Command) -> Layout:
    name, parameters = COMMAND_PARAMETERS[command]
    head = tuple((f"packetInfo.{field}", code) for field, code in COMMAND_CT.fields)
    return Layout(name, head + _ints("", *parameters))


# --- packets, decoded ----------------------------------------------------------------------------


@dataclass(frozen=True)
class CommandPacket:
    """A command (client to server): its number and 32-bit parameters."""

    command: int
    parameters: tuple[int, ...] = ()


@dataclass(frozen=True)
class CommandReply:
    """BasicCommandRT: the answer to a command (its data, for a Get, not decoded)."""

    command: int
    status: int


@dataclass(frozen=True)
class ErrorResponse:
    """ErrorResponseT: an error, tied to a command by its number (ES_C_Unknown: to none)."""

    command: int
    status: int


@dataclass(frozen=True)
class StatusChange:
    """SystemStatusChangeT."""

    change: int


@dataclass(frozen=True)
class SingleResult:
    """SingleMeasResultT or, extended, SingleMeasResult2T: one stationary measurement, in the units and
    coordinate system type set. `covariance`/`apriori_covariance` (12, 13, 23) only in the extended form."""

    status: int
    meas_mode: int
    try_mode: bool
    values: tuple[float, float, float]
    std: tuple[float, float, float]
    std_total: float
    apriori_std: tuple[float, float, float]
    apriori_std_total: float
    temperature: float
    pressure: float
    humidity: float
    covariance: tuple[float, float, float] | None = None
    apriori_covariance: tuple[float, float, float] | None = None

    @property
    def extended(self) -> bool:
        return self.covariance is not None


@dataclass(frozen=True)
class MultiResult:
    """MultiMeasResultT or, extended, MultiMeasResult2T: a continuous packet's records, as arrays."""

    status: int
    meas_mode: int
    try_mode: bool
    temperature: float
    pressure: float
    humidity: float
    record_status: np.ndarray
    """(n,) ES_MeasurementStatus."""
    times: np.ndarray
    """(n, 2) lTime1, lTime2."""
    values: np.ndarray
    """(n, 3) dVal1-3."""
    apriori: np.ndarray | None = None
    """(n, 7) dAprioriStd1-3, dAprioriStdTotal, dAprioriCovar12, 13, 23 (extended only)."""


Packet = CommandPacket | CommandReply | ErrorResponse | StatusChange | SingleResult | MultiResult


def _header(size: int, data_type: DataType) -> tuple[int, int]:
    return size, int(data_type)


def encode(packet: Packet) -> bytes:
    """The packet's bytes, size and type in its header."""
    match packet:
        case CommandPacket(command=command, parameters=parameters):
            # Every parameter of every command this driver sends is 32-bit (command_layout).
            size = COMMAND_CT.size + 4 * len(parameters)
            return struct.pack(f"<iii{len(parameters)}i", *_header(size, DataType.COMMAND), command, *parameters)
        case CommandReply(command=command, status=status):
            return COMMAND_RT.format.pack(*_header(COMMAND_RT.size, DataType.COMMAND), command, status)
        case ErrorResponse(command=command, status=status):
            return ERROR_RESPONSE.format.pack(*_header(ERROR_RESPONSE.size, DataType.ERROR), command, status)
        case StatusChange(change=change):
            return STATUS_CHANGE.format.pack(*_header(STATUS_CHANGE.size, DataType.SYSTEM_STATUS_CHANGE), change)
        case SingleResult() if packet.extended:
            assert packet.covariance is not None and packet.apriori_covariance is not None
            layout = SINGLE_RESULT_2
            return layout.format.pack(
                *_header(layout.size, DataType.SINGLE_MEAS_RESULT_2), packet.status, packet.meas_mode,
                int(packet.try_mode), *packet.values, *packet.std, packet.std_total, *packet.covariance,
                0.0, 0.0, 0.0, *packet.apriori_std, packet.apriori_std_total, *packet.apriori_covariance,
                packet.temperature, packet.pressure, packet.humidity,
            )  # fmt: skip
        case SingleResult():
            layout = SINGLE_RESULT
            return layout.format.pack(
                *_header(layout.size, DataType.SINGLE_MEAS_RESULT), packet.status, packet.meas_mode,
                int(packet.try_mode), *packet.values, *packet.std, packet.std_total, 0.0, 0.0, 0.0,
                *packet.apriori_std, packet.apriori_std_total, packet.temperature, packet.pressure, packet.humidity,
            )  # fmt: skip
        case MultiResult():
            return _encode_multi(packet)
    raise TypeError(f"not a packet: {packet!r}")


def _record_dtype(extended: bool) -> np.dtype:
    fields = [("status", "<i4"), ("time", "<i4", (2,)), ("values", "<f8", (3,))]
    return np.dtype(fields + ([("apriori", "<f8", (7,))] if extended else []))


def _encode_multi(packet: MultiResult) -> bytes:
    extended = packet.apriori is not None
    records = np.zeros(len(packet.values), dtype=_record_dtype(extended))
    records["status"], records["time"], records["values"] = packet.record_status, packet.times, packet.values
    if extended:
        records["apriori"] = packet.apriori
    size = MULTI_HEAD.size + records.nbytes
    data_type = DataType.MULTI_MEAS_RESULT_2 if extended else DataType.MULTI_MEAS_RESULT
    head = MULTI_HEAD.format.pack(
        size, int(data_type), packet.status, len(records), packet.meas_mode, int(packet.try_mode),
        packet.temperature, packet.pressure, packet.humidity,
    )  # fmt: skip
    return head + records.tobytes()


# --- the decoder ---------------------------------------------------------------------------------

FIXED_SIZES = {
    DataType.ERROR: ERROR_RESPONSE.size,
    DataType.SYSTEM_STATUS_CHANGE: STATUS_CHANGE.size,
    DataType.SINGLE_MEAS_RESULT: SINGLE_RESULT.size,
    DataType.SINGLE_MEAS_RESULT_2: SINGLE_RESULT_2.size,
}
"""The types whose size the header fixes."""


def packet_size_problem(size: int, data_type: int) -> str | None:
    """Why a header's size cannot be its packet's (None: it can): what a reader checks before it waits for
    the rest of a packet."""
    if size < 12:
        return f"a packet header says {size} bytes, less than the 12 of the smallest packet"
    if size > MAX_PACKET_SIZE:
        return f"a packet header says {size} bytes, more than the {MAX_PACKET_SIZE} this driver takes"
    try:
        kind = DataType(data_type)
    except ValueError:
        return f"a packet of type {data_type}, not an ES_DataType"
    if kind in FIXED_SIZES and size != FIXED_SIZES[kind]:
        return f"a {kind.name} packet of {size} bytes, not the {FIXED_SIZES[kind]} its type has"
    if kind == DataType.COMMAND and size < COMMAND_CT.size:
        return f"a command packet of {size} bytes, less than the {COMMAND_CT.size} of BasicCommandCT"
    if kind in (DataType.MULTI_MEAS_RESULT, DataType.MULTI_MEAS_RESULT_2):
        record = (MEAS_VALUE_2 if kind == DataType.MULTI_MEAS_RESULT_2 else MEAS_VALUE).size
        if size < MULTI_HEAD.size or (size - MULTI_HEAD.size) % record:
            return f"a {kind.name} packet of {size} bytes, not {MULTI_HEAD.size} + a multiple of {record}"
    return None


def decode(data: bytes, from_client: bool = False) -> Packet | None:
    """The packet `data` holds whole (its header's size is len(data)); None for a valid packet of a type this
    driver does not use (a probe's, a nivel's). `from_client`: a command packet is a command, not a reply.
    A TpiError names what is wrong."""
    if len(data) < HEADER_SIZE:
        raise TpiError(f"a packet of {len(data)} bytes, shorter than its header")
    size, data_type = struct.unpack_from("<ii", data)
    problem = packet_size_problem(size, data_type) or (
        None if size == len(data) else f"a packet of {len(data)} bytes whose header says {size}"
    )
    if problem:
        raise TpiError(problem)
    kind = DataType(data_type)
    if kind == DataType.COMMAND:
        command = struct.unpack_from("<i", data, 8)[0]
        if from_client:
            count = (size - COMMAND_CT.size) // 4
            return CommandPacket(command, struct.unpack_from(f"<{count}i", data, COMMAND_CT.size))
        if size < COMMAND_RT.size:
            raise TpiError(f"a command reply of {size} bytes, less than the {COMMAND_RT.size} of BasicCommandRT")
        return CommandReply(*struct.unpack_from("<ii", data, 8))
    if kind == DataType.ERROR:
        return ErrorResponse(*ERROR_RESPONSE.format.unpack(data)[2:])
    if kind == DataType.SYSTEM_STATUS_CHANGE:
        return StatusChange(STATUS_CHANGE.format.unpack(data)[2])
    if kind in (DataType.SINGLE_MEAS_RESULT, DataType.SINGLE_MEAS_RESULT_2):
        return _decode_single(data, kind == DataType.SINGLE_MEAS_RESULT_2)
    if kind in (DataType.MULTI_MEAS_RESULT, DataType.MULTI_MEAS_RESULT_2):
        return _decode_multi(data, kind == DataType.MULTI_MEAS_RESULT_2)
    return None


def _decode_single(data: bytes, extended: bool) -> SingleResult:
    v = (SINGLE_RESULT_2 if extended else SINGLE_RESULT).format.unpack(data)
    status, mode, try_mode, d = v[2], v[3], bool(v[4]), v[5:]
    if extended:
        return SingleResult(status, mode, try_mode, d[0:3], d[3:6], d[6], d[13:16], d[16], d[20], d[21], d[22],
                            covariance=d[7:10], apriori_covariance=d[17:20])  # fmt: skip
    return SingleResult(status, mode, try_mode, d[0:3], d[3:6], d[6], d[10:13], d[13], d[14], d[15], d[16])


def _decode_multi(data: bytes, extended: bool) -> MultiResult:
    head = MULTI_HEAD.format.unpack_from(data)
    status, count, mode, try_mode, temperature, pressure, humidity = head[2:]
    dtype = _record_dtype(extended)
    if not 0 <= count <= MAX_RESULTS or MULTI_HEAD.size + count * dtype.itemsize != len(data):
        raise TpiError(f"a continuous packet of {len(data)} bytes says it holds {count} records of "
                       f"{dtype.itemsize} bytes")  # fmt: skip
    records = np.frombuffer(data, dtype=dtype, offset=MULTI_HEAD.size, count=count)
    return MultiResult(
        status, mode, bool(try_mode), temperature, pressure, humidity, records["status"].copy(),
        records["time"].astype(np.int64), records["values"].copy(),
        records["apriori"].copy() if extended else None,
    )  # fmt: skip


# --- the header's names ---------------------------------------------------------------------------

ENUM_PREFIXES: dict[type[IntEnum], str] = {
    DataType: "ES_DT_",
    Command: "ES_C_",
    ResultStatus: "ES_RS_",
    MeasMode: "ES_MM_",
    MeasurementStatus: "ES_MS_",
    SystemStatusChange: "ES_SSC_",
    StatisticMode: "ES_SM_",
    LengthUnit: "ES_LU_",
    AngleUnit: "ES_AU_",
    TemperatureUnit: "ES_TU_",
    PressureUnit: "ES_PU_",
    HumidityUnit: "ES_HU_",
    CoordinateSystemType: "ES_CS_",
    SystemParameter: "ES_SP_",
}
_C_NAMES: dict[tuple[type[IntEnum], str], str] = {
    (ResultStatus, "ALL_OK"): "ES_RS_AllOK",
    (ResultStatus, "PARAMETER_1_OUT_OF_RANGE_OK"): "ES_RS_Parameter1OutOfRangeOK",
    (ResultStatus, "PARAMETER_1_OUT_OF_RANGE_NOK"): "ES_RS_Parameter1OutOfRangeNOK",
    (ResultStatus, "NO_SENSOR_BATTERY"): "ES_RS_No_Sensor_Battery",
    (ResultStatus, "ADM_HARDWARE_PROBLEM"): "ES_RS_ADMHardwareProblem",
    (ResultStatus, "ATR_HARDWARE_PROBLEM"): "ES_RS_ATRHardwareProblem",
    (MeasurementStatus, "ALL_OK"): "ES_MS_AllOK",
    (MeasurementStatus, "SPEED_EXCEEDED"): "ES_MS_SpeedExeeded",  # the header's spelling
    (SystemStatusChange, "MEAS_STATUS_NOT_READY"): "ES_SSC_MeasStatus_NotReady",
    (SystemStatusChange, "MEAS_STATUS_BUSY"): "ES_SSC_MeasStatus_Busy",
    (SystemStatusChange, "MEAS_STATUS_READY"): "ES_SSC_MeasStatus_Ready",
    (SystemStatusChange, "TP_CONNECTION_CLOSING"): "ES_SSC_TPConnectionClosing",
    (PressureUnit, "HPASCAL"): "ES_PU_HPascal",
    (HumidityUnit, "RH"): "ES_HU_RH",
    (PressureUnit, "KPASCAL"): "ES_PU_KPascal",
    (PressureUnit, "MMHG"): "ES_PU_MmHg",
    (PressureUnit, "INH2O"): "ES_PU_InH2O",
    (PressureUnit, "INHG"): "ES_PU_InHg",
}
"""The names that are not the words of ours capitalized and joined."""


def c_name(member: IntEnum) -> str:
    """The header's name of an enum value (ES_C_SetUnits for Command.SET_UNITS)."""
    # Keyed by type and name: IntEnum members of equal value are equal whatever their enum.
    if (type(member), member.name) in _C_NAMES:
        return _C_NAMES[type(member), member.name]
    if isinstance(member, CoordinateSystemType):
        return ENUM_PREFIXES[CoordinateSystemType] + member.name  # RHR, SCW: capitals in the header too
    words = member.name.split("_")
    return ENUM_PREFIXES[type(member)] + "".join(word.capitalize() if not word.isdigit() else word for word in words)


def layouts() -> list[Layout]:
    """Every struct layout this module packs or unpacks."""
    commands = [command_layout(command) for command in COMMAND_PARAMETERS]
    return [COMMAND_CT, COMMAND_RT, ERROR_RESPONSE, STATUS_CHANGE, SINGLE_RESULT, SINGLE_RESULT_2, MEAS_VALUE,
            MEAS_VALUE_2, *commands]  # fmt: skip
