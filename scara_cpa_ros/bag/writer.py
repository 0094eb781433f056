"""A rosbag2 directory with MCAP storage, written as messages arrive and flushed often."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, BinaryIO

import yaml
from mcap.writer import CompressionType, Writer

from scara_cpa_ros.bag.metadata import ROS_DISTRO, BagSummary, TopicRecord, write_metadata
from scara_cpa_ros.bag.types import message_definition, type_hash
from scara_cpa_ros.errors import BagError

# Small chunks, flushed at least this often: a killed recording loses at most this much.
CHUNK_SIZE = 64 * 1024
FLUSH_PERIOD_S = 0.5
CUSTOM_DATA_RECORD = "scara_cpa_ros"


class BagWriter:
    """Writes serialized (CDR) messages to `<path>/<name>.mcap`, and metadata.yaml on close.

    Until close, the MCAP file holds every flushed chunk; `scara-cpa bag recover` rebuilds
    metadata.yaml (and the MCAP summary) from it, as `ros2 bag reindex` would.
    """

    def __init__(self, path: Path, custom_data: dict[str, str] | None = None) -> None:
        if path.exists():
            raise BagError(f"{path} exists: choose another bag name; a recording never replaces one")
        try:
            path.mkdir(parents=True)
            self._stream: BinaryIO = (path / f"{path.name}.mcap").open("xb")
        except OSError as error:
            raise BagError(f"{path}: cannot create the bag ({error.strerror}): choose a writable place") from None
        self.path = path
        self.summary = BagSummary(f"{path.name}.mcap", custom_data=dict(custom_data or {}))
        self._writer = Writer(self._stream, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="scara_cpa_ros")
        self._writer.add_metadata("rosbag2", {"ROS_DISTRO": ROS_DISTRO})
        if custom_data:
            # Kept in the MCAP file too, so that a recovered bag gets its custom_data back.
            self._writer.add_metadata(CUSTOM_DATA_RECORD, dict(custom_data))
        self._channels: dict[str, tuple[int, TopicRecord]] = {}
        self._schemas: dict[str, int] = {}
        self._last_flush = time.monotonic()
        self._closed = False

    @property
    def topics(self) -> list[str]:
        return list(self._channels)

    def add_topic(self, name: str, type_name: str, offered_qos: list[dict[str, Any]]) -> None:
        if name in self._channels:
            return
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                type_name, "ros2msg", message_definition(type_name).encode()
            )
        record = TopicRecord(name, type_name, type_hash(type_name), offered_qos)
        channel = self._writer.register_channel(
            name,
            "cdr",
            self._schemas[type_name],
            {"offered_qos_profiles": yaml.safe_dump(offered_qos, sort_keys=False), "topic_type_hash": record.type_hash},
        )
        self.summary.topics.append(record)
        self._channels[name] = (channel, record)

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int | None = None) -> None:
        channel, record = self._channels[topic]
        self._writer.add_message(channel, log_time_ns, bytes(data), publish_time_ns or log_time_ns)
        self.summary.count(log_time_ns, record)
        if time.monotonic() - self._last_flush > FLUSH_PERIOD_S:
            self.flush()

    def flush(self) -> None:
        """Ends the chunk in progress and pushes it to the disk."""
        self._writer.flush()
        self._last_flush = time.monotonic()

    def close(self) -> None:
        """Finishes the MCAP file (summary and index) and writes metadata.yaml."""
        if self._closed:
            return
        self._closed = True
        try:
            self._writer.finish()
            self._stream.close()
        except OSError as error:
            raise BagError(f"{self.path}: cannot finish the bag ({error.strerror}): free space, then run "
                           f"scara-cpa bag recover {self.path}") from None  # fmt: skip
        write_metadata(self.path, self.summary)
