"""The driver's TPI session against the simulated server's, through the bytes of every packet (encoded, cut
into reads, framed, decoded): every length and angle unit with both coordinate system types, every way a
measurement fails, results before and after their reply, unsolicited packets, and the continuous mode."""

from __future__ import annotations

import numpy as np
import pytest

from scara_cpa_ros.emscon.coordinates import TrackerUnits
from scara_cpa_ros.emscon.driver import (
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
from scara_cpa_ros.emscon.packets import (
    AngleUnit,
    Command,
    CommandPacket,
    CoordinateSystemType,
    ErrorResponse,
    LengthUnit,
    ResultStatus,
    decode,
    encode,
)
from scara_cpa_ros.emscon.server import Measure, Send, Stream, TpiServer
from scara_cpa_ros.sim.instruments import TrackerNoise
from scara_cpa_ros.status import Level

TARGET = np.array([0.9, -1.6, -0.35])
"""Where the target is, tracker frame, m (the paper's cell: about 2 m away)."""


class Session:
    """A driver and a server joined by their bytes, read in pieces of `cut` bytes."""

    def __init__(self, units: TrackerUnits, failures: float = 0.0, seed: int = 1, cut: int = 7) -> None:
        self.driver = TpiDriver(DriverSettings(units=units, initialize=True))
        self.server = TpiServer(TrackerNoise(), np.random.default_rng(seed), failures, clock_offset_ns=123_456_789)
        self.cut, self.now = cut, 10**18
        self.to_server, self.to_driver = PacketReader(), PacketReader()
        self.out: list = []
        self.streaming = False
        self._carry(self.driver.connected(self.now))

    def _bytes(self, reader: PacketReader, data: bytes) -> list[bytes]:
        return [p for i in range(0, len(data), self.cut) for p in reader.feed(data[i : i + self.cut])]

    def _carry(self, actions: list) -> None:
        """Every action of the driver: its commands to the server, whose answers come back; the rest kept."""
        for action in actions:
            if isinstance(action, SendPacket):
                for data in self._bytes(self.to_server, encode(action.packet)):
                    command = decode(data, from_client=True)
                    assert isinstance(command, CommandPacket)
                    self._serve(self.server.command(self.now, command))
            else:
                self.out.append(action)

    def _serve(self, actions: list) -> None:
        for action in actions:
            if isinstance(action, Send):
                for data in self._bytes(self.to_driver, encode(action.packet)):
                    self._carry(self.driver.packet(self.now, decode(data)))
            elif isinstance(action, Measure):
                self.now = max(self.now, action.done_ns)
                self._serve(self.server.measured(TARGET))
            elif isinstance(action, Stream):
                self.streaming = action.on

    def measure(self, request: int) -> tuple[MeasureAnswer, list[Reading]]:
        start = len(self.out)
        self._carry(self.driver.measure(self.now, request))
        new = self.out[start:]
        (answer,) = [a for a in new if isinstance(a, MeasureAnswer)]
        return answer, [a for a in new if isinstance(a, Reading)]


UNITS = [TrackerUnits(length, angle, system) for length in LengthUnit for angle in AngleUnit
         for system in (CoordinateSystemType.RHR, CoordinateSystemType.SCW)]  # fmt: skip


@pytest.mark.parametrize("units", UNITS, ids=lambda u: f"{u.length.name}-{u.angle.name}-{u.system.name}")
def test_a_reading_is_in_metres_in_the_tracker_frame_whatever_the_units_and_coordinates(units):
    session = Session(units)
    assert session.driver.ready and not [s for s in session.out if isinstance(s, Status) and s.level != Level.OK
                                         and "ES_C_UNKNOWN" not in s.message]  # fmt: skip
    readings = []
    for request in range(20):
        answer, got = session.measure(request)
        assert answer.success and answer.message == f"measured stamp_ns={got[0].stamp_ns}"
        readings.append(got[0])
    p = np.array([r.p for r in readings])
    assert np.allclose(p.mean(axis=0), TARGET, atol=3e-5)  # the noise of 20 readings of a 15 um tracker
    # The covariance the tracker states, in m^2 and the tracker frame: the spread across the beam it predicts.
    covariance = readings[0].covariance
    beam = TARGET / np.linalg.norm(TARGET)
    assert 1e-12 < beam @ covariance @ beam < np.trace(covariance) / 2  # far less along the beam than across


def test_an_error_of_command_unknown_after_initialize_is_not_taken_for_initialize_s_answer():
    session = Session(TrackerUnits())
    warnings = [s.message for s in session.out if isinstance(s, Status) and s.level == Level.WARN]
    assert warnings == ["tracker error WARMED_UP_STATE_REACHED (command ES_C_UNKNOWN, none pending of that "
                        "number): noted"]  # fmt: skip
    assert session.driver.ready


def test_every_failed_measurement_is_a_lost_reading_and_never_a_point():
    session = Session(TrackerUnits(), failures=0.5, seed=3)
    outcomes = [session.measure(request) for request in range(60)]
    failed = [answer for answer, readings in outcomes if not answer.success]
    assert len(failed) > 15 and all(not readings for answer, readings in outcomes if not answer.success)
    whys = {answer.message.split(":")[1].split(";")[0].strip() for answer in failed}
    # The three ways: a reply not OK, an ErrorResponseT for StartMeasurement, a result not OK.
    assert whys == {"ES_C_START_MEASUREMENT answered SYSTEM_NOT_READY_FOR_MEASUREMENT",
                    "the measurement's result is SYSTEM_NOT_READY_FOR_MEASUREMENT"}  # fmt: skip
    assert session.driver.lost == len(failed) and session.driver.readings == 60 - len(failed)


def test_the_continuous_mode_gives_batches_on_one_clock_and_drops_bad_records():
    session = Session(TrackerUnits(LengthUnit.MICRON, AngleUnit.GON, CoordinateSystemType.SCW))
    session._carry(session.driver.continuous(session.now, 5, True))
    assert session.streaming and ContinuousAnswer(5, True, "continuous mode switched") in session.out
    instants = session.now + np.arange(100) * 1_000_000
    session._serve(session.server.stream(instants, np.tile(TARGET, (100, 1))))
    session.now += 10**9
    session._serve(session.server.stream(instants + 10**8, np.tile(TARGET, (100, 1)), broken=True))
    batches = [a for a in session.out if isinstance(a, Batch)]
    assert [len(b.stamps_ns) for b in batches] == [100, 100]
    # One offset for the connection: the tracker's spacing of 1 ms kept exactly, the second batch 0.1 s on.
    assert np.all(np.diff(batches[0].stamps_ns) == 1_000_000)
    assert batches[1].stamps_ns[0] - batches[0].stamps_ns[0] == 10**8
    assert np.allclose(batches[0].p.mean(axis=0), TARGET, atol=1e-5) and session.driver.dropped == 1
    answer, readings = session.measure(9)  # out of the continuous mode for it, and back into it after
    assert answer.success and readings and session.streaming
    session._carry(session.driver.continuous(session.now, 6, False))
    assert not session.streaming and ContinuousAnswer(6, True, "continuous mode switched") in session.out


def test_a_silent_tracker_and_unreadable_bytes_each_give_one_error_and_a_reconnect():
    session = Session(TrackerUnits())
    session.driver._queue.append((CommandPacket(Command.START_MEASUREMENT), None))
    actions = session.driver._send_next(session.now)  # sent, never answered
    assert [type(a) for a in actions] == [SendPacket]
    out = session.driver.tick(session.now + 6 * 10**9)
    assert [type(a) for a in out] == [Status, Reconnect] and out[0].level == Level.ERROR
    assert "no reply to START_MEASUREMENT within 5 s" in out[0].message
    out = session.driver.broken("a packet header says 4 bytes")
    assert out[-1].after_s > out[-1].after_s / 2 and "unreadable bytes" in out[0].message


def test_a_reply_for_a_command_not_pending_is_set_aside():
    session = Session(TrackerUnits())
    out = session.driver.packet(session.now, ErrorResponse(Command.SET_UNITS, ResultStatus.WRONG_PARAMETER))
    assert [a.level for a in out] == [Level.WARN]


def test_a_second_client_refused_is_one_clear_error():
    session = Session(TrackerUnits())
    out = session.driver.packet(session.now, ErrorResponse(Command.UNKNOWN, ResultStatus.MULTI_CONNECTIONS_NOT_ALLOWED))
    errors = [a for a in out if isinstance(a, Status) and a.level == Level.ERROR]
    assert len(errors) == 1 and "refuses a second client" in errors[0].message and isinstance(out[-1], Reconnect)


def test_packets_in_any_order_never_raise_and_never_give_a_reading_no_measurement_asked_for():
    """Replies to nothing, results unasked, errors of any command, in random order, between real requests."""
    from scara_cpa_ros.emscon.packets import CommandReply, MultiResult, SingleResult, StatusChange

    rng = np.random.default_rng(11)
    session = Session(TrackerUnits(), failures=0.3, seed=2)
    driver = session.driver
    single = SingleResult(0, 0, False, (900.0, -1600.0, -350.0), (0.01,) * 3, 0.02, (0.01,) * 3, 0.02, 20, 1013, 45)
    multi = MultiResult(0, 1, False, 20, 1013, 45, np.zeros(2, np.int32), np.ones((2, 2), np.int64), np.ones((2, 3)))
    readings_asked = 0
    for trial in range(2000):
        choice = int(rng.integers(6))
        before = sum(isinstance(a, Reading) for a in session.out)
        if choice == 0:
            answer, _ = session.measure(trial)
            readings_asked += answer.success
            continue
        status, command = int(rng.integers(0, 13)), int(rng.choice(list(Command)))
        packet = [CommandReply(command, status), ErrorResponse(int(rng.integers(0, 150)), status),
                  StatusChange(int(rng.integers(1000))), single, multi][choice - 1]  # fmt: skip
        session._carry(driver.packet(session.now, packet))
        if driver._measurement is None:
            assert sum(isinstance(a, Reading) for a in session.out) == before  # no reading no one asked for
    assert readings_asked == driver.readings


def test_a_pose_measured_again_carries_the_re_seating_error_as_tracker_sim_s_does():
    from scara_cpa_ros.emscon.packets import SingleResult

    server = TpiServer(TrackerNoise(0.0, 0.0, 0.0, reseat_std_m=8e-6), np.random.default_rng(3))
    values = []
    for _ in range(50):
        server.command(0, CommandPacket(Command.START_MEASUREMENT))
        (result,) = [a.packet for a in server.measured(TARGET) if isinstance(a.packet, SingleResult)]
        values.append(np.array(result.values) * 1e-3)  # mm, the default units
    assert np.allclose(values[0], TARGET, atol=1e-12)  # the first: nothing to re-seat, and no other noise
    spread = np.std(np.array(values[1:]), axis=0)
    assert np.all((4e-6 < spread) & (spread < 12e-6)), spread  # each repeat: the target put back, 8 um a coordinate
