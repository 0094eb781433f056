"""TPI packets cut out of a TCP byte stream: a packet may come split across reads (its size field too), or
several in one read."""

from __future__ import annotations

import struct

from scara_cpa_ros.emscon.packets import HEADER_SIZE, packet_size_problem
from scara_cpa_ros.errors import TpiError


class PacketReader:
    """Fed the bytes as they are read, gives each whole packet's bytes; a header whose size cannot be its
    packet's raises a TpiError at once (the connection is then beyond repair: where the next packet starts
    is unknown)."""

    def __init__(self) -> None:
        self._buffer = bytearray()

    def feed(self, data: bytes) -> list[bytes]:
        self._buffer += data
        packets = []
        while len(self._buffer) >= HEADER_SIZE:
            size, data_type = struct.unpack_from("<ii", self._buffer)
            problem = packet_size_problem(size, data_type)
            if problem:
                raise TpiError(problem)
            if len(self._buffer) < size:
                break
            packets.append(bytes(self._buffer[:size]))
            del self._buffer[:size]
        return packets

    @property
    def pending(self) -> int:
        """Bytes of a packet begun but not whole yet."""
        return len(self._buffer)
