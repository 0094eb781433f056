"""One MCAP file of the ros2 profile, as rosbag2 writes it: schemas with definitions, channels with QoS."""

from __future__ import annotations

from pathlib import Path
from typing import Any, BinaryIO

import yaml
from mcap.writer import CompressionType, Writer

from scara_cpa_ros.bag.metadata import ROS_DISTRO
from scara_cpa_ros.bag.types import message_definition, type_hash
from scara_cpa_ros.errors import BagError

CHUNK_SIZE = 64 * 1024
"""Small chunks: what a killed recording loses is at most the chunk in progress."""
CUSTOM_DATA_RECORD = "scara_cpa_ros"
"""The MCAP metadata record that keeps the bag's custom_data, so that a recovered bag gets it back."""


class McapFile:
    """One MCAP file of the ros2 profile: schemas with their definitions, channels with their QoS."""

    def __init__(self, path: Path, custom_data: dict[str, str] | None = None) -> None:
        try:
            self._stream: BinaryIO = path.open("xb")
        except OSError as error:
            raise BagError(f"{path}: cannot create the file ({error.strerror}): choose a writable place") from None
        self.path = path
        self._writer = Writer(self._stream, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="scara_cpa_ros")
        self._writer.add_metadata("rosbag2", {"ROS_DISTRO": ROS_DISTRO})
        if custom_data:
            # Kept in the file too, so that a recovered bag gets its custom_data back.
            self._writer.add_metadata(CUSTOM_DATA_RECORD, dict(custom_data))
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}

    def add_topic(self, name: str, type_name: str, offered_qos: list[dict[str, Any]]) -> None:
        if name in self._channels:
            return
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                type_name, "ros2msg", message_definition(type_name).encode()
            )
        self._channels[name] = self._writer.register_channel(
            name,
            "cdr",
            self._schemas[type_name],
            {
                "offered_qos_profiles": yaml.safe_dump(offered_qos, sort_keys=False),
                "topic_type_hash": type_hash(type_name),
            },
        )

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int | None = None) -> None:
        self._writer.add_message(self._channels[topic], log_time_ns, bytes(data), publish_time_ns or log_time_ns)

    def flush(self) -> None:
        self._writer.flush()

    def close(self) -> None:
        self._writer.finish()
        self._stream.close()

    def __enter__(self) -> McapFile:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()
