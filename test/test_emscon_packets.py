"""emScon TPI packets: every layout and enum value against the table made from Leica's header
(test/data/emscon_layouts.json, scripts/emscon_layouts.py), encode/decode both ways, packets cut anywhere in
a byte stream, and fuzzed bytes that give a TpiError, never another exception or a packet."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest

from scara_cpa_ros.emscon.framing import PacketReader
from scara_cpa_ros.emscon.packets import (
    ENUM_PREFIXES,
    MEAS_VALUE,
    MEAS_VALUE_2,
    MULTI_HEAD,
    Command,
    CommandPacket,
    CommandReply,
    DataType,
    ErrorResponse,
    MultiResult,
    ResultStatus,
    SingleResult,
    StatusChange,
    c_name,
    decode,
    encode,
    layouts,
)
from scara_cpa_ros.errors import TpiError

TABLE = json.loads((Path(__file__).parent / "data" / "emscon_layouts.json").read_text())


def test_the_table_is_of_the_header_our_layouts_are_written_for():
    assert TABLE["api_version"] == "3.6" and "beckjac/emscon_ros" in TABLE["source"]


@pytest.mark.parametrize("layout", layouts(), ids=lambda layout: layout.name)
def test_each_layout_has_the_size_and_offsets_of_the_header_s_struct(layout):
    struct_ = TABLE["structs"][layout.name]
    assert layout.size == struct_["size"]
    assert layout.offsets() == struct_["offsets"]


@pytest.mark.parametrize("name, record", [("MultiMeasResultT", MEAS_VALUE), ("MultiMeasResult2T", MEAS_VALUE_2)])
def test_a_continuous_packet_is_its_head_then_its_records(name, record):
    struct_ = TABLE["structs"][name]
    head = {field: at for field, at in struct_["offsets"].items() if field != "data"}
    assert head == MULTI_HEAD.offsets() and struct_["offsets"]["data"] == MULTI_HEAD.size
    assert struct_["size"] == MULTI_HEAD.size + record.size  # data[1]: one record in the struct itself


def test_every_enum_value_is_the_header_s():
    ours = {c_name(member): int(member) for enum in ENUM_PREFIXES for member in enum}
    assert ours == {name: TABLE["enums"][name] for name in ours}


SINGLE = SingleResult(0, 0, False, (1.5, -0.25, 0.4), (1e-6, 2e-6, 3e-6), 4e-6, (5e-6, 6e-6, 7e-6), 8e-6, 20.5,
                      1013.2, 45.0)  # fmt: skip
EXTENDED = SingleResult(0, 0, True, (1.5, -0.25, 0.4), (1e-6, 2e-6, 3e-6), 4e-6, (5e-6, 6e-6, 7e-6), 8e-6, 20.5,
                        1013.2, 45.0, (1e-13, 2e-13, 3e-13), (4e-13, 5e-13, 6e-13))  # fmt: skip


def _multi(count: int, extended: bool) -> MultiResult:
    rng = np.random.default_rng(count)
    apriori = rng.normal(size=(count, 7)) if extended else None
    return MultiResult(0, 1, False, 21.0, 1000.0, 40.0, rng.integers(0, 5, count).astype(np.int32),
                       rng.integers(0, 10**6, (count, 2)), rng.normal(size=(count, 3)), apriori)  # fmt: skip


def _equal(a: object, b: object) -> bool:
    if isinstance(a, MultiResult) and isinstance(b, MultiResult):
        arrays = ("record_status", "times", "values")
        same = all(np.array_equal(getattr(a, n), getattr(b, n)) for n in arrays)
        return same and (a.apriori is None) == (b.apriori is None) and (a.apriori is None or np.array_equal(
            a.apriori, b.apriori)) and (a.status, a.temperature) == (b.status, b.temperature)  # fmt: skip
    return a == b


@pytest.mark.parametrize(
    "packet, client",
    [(CommandPacket(Command.SET_UNITS, (0, 0, 0, 0, 0)), True), (CommandPacket(Command.START_MEASUREMENT), True),
     (CommandReply(Command.INITIALIZE, ResultStatus.ALL_OK), False),
     (ErrorResponse(Command.UNKNOWN, ResultStatus.NOT_IMPLEMENTED), False), (StatusChange(27), False),
     (SINGLE, False), (EXTENDED, False), (_multi(0, False), False), (_multi(7, False), False),
     (_multi(5, True), False)],
)  # fmt: skip
def test_each_packet_decodes_to_what_was_encoded(packet, client):
    data = encode(packet)
    assert struct.unpack_from("<i", data)[0] == len(data)
    assert _equal(decode(data, from_client=client), packet)


def test_a_continuous_packet_is_48_bytes_and_36_or_92_a_record():
    assert len(encode(_multi(10, False))) == 48 + 10 * 36 and len(encode(_multi(10, True))) == 48 + 10 * 92
    assert struct.unpack_from("<ii", encode(_multi(1, True))) == (140, DataType.MULTI_MEAS_RESULT_2)


def test_packets_cut_anywhere_in_the_stream_come_out_whole_and_in_order():
    stream = b"".join(encode(p) for p in (SINGLE, StatusChange(26), _multi(3, True), EXTENDED))
    for cut in range(1, 40):  # a read boundary inside the size field too
        reader = PacketReader()
        pieces = [stream[i : i + cut] for i in range(0, len(stream), cut)]
        packets = [packet for piece in pieces for packet in reader.feed(piece)]
        assert [decode(p).__class__.__name__ for p in packets] == ["SingleResult", "StatusChange", "MultiResult",
                                                                    "SingleResult"]  # fmt: skip
        assert reader.pending == 0
    assert len(PacketReader().feed(stream)) == 4  # several packets in one read


@pytest.mark.parametrize(
    "header, problem",
    [((4, 0), "less than the 12"), ((2**30, 0), "more than the"), ((16, 55), "not an ES_DataType"),
     ((20, DataType.SYSTEM_STATUS_CHANGE), "not the 12 its type has"), ((100, DataType.SINGLE_MEAS_RESULT), "156"),
     ((50, DataType.MULTI_MEAS_RESULT), "48 \\+ a multiple of 36"), ((-1, 0), "less than the 12")],
)  # fmt: skip
def test_a_header_of_an_impossible_size_is_refused_at_once(header, problem):
    with pytest.raises(TpiError, match=problem):
        PacketReader().feed(struct.pack("<ii", *header))


def test_a_continuous_packet_whose_count_disagrees_with_its_size_is_refused():
    data = bytearray(encode(_multi(3, False)))
    struct.pack_into("<i", data, 12, 4)  # lNumberOfResults
    with pytest.raises(TpiError, match="says it holds 4 records"):
        decode(bytes(data))


def test_fuzzed_bytes_give_a_tpi_error_or_a_packet_never_another_exception():
    rng = np.random.default_rng(7)
    valid = [encode(p) for p in (SINGLE, EXTENDED, _multi(4, True), _multi(2, False), StatusChange(999),
                                 ErrorResponse(49, 10014), CommandReply(49, 0))]  # fmt: skip
    for trial in range(3000):
        base = bytearray(valid[trial % len(valid)])
        match trial % 4:
            case 0:
                data = bytes(rng.integers(0, 256, int(rng.integers(0, 300)), dtype=np.uint8))
            case 1:
                data = bytes(base[: int(rng.integers(0, len(base)))])
            case 2:
                for _ in range(int(rng.integers(1, 6))):
                    base[int(rng.integers(0, len(base)))] = int(rng.integers(0, 256))
                data = bytes(base)
            case _:
                data = bytes(base) + bytes(rng.integers(0, 256, int(rng.integers(1, 50)), dtype=np.uint8))
        reader = PacketReader()
        try:
            for packet in reader.feed(data):
                decode(packet)
        except TpiError:
            pass
