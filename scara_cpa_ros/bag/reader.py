"""Reading a rosbag2 MCAP directory: its topics and messages, in log-time order."""

from __future__ import annotations

import heapq
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.reader import make_reader

from scara_cpa_ros.bag.metadata import read_metadata
from scara_cpa_ros.errors import BagError


@dataclass(frozen=True)
class BagMessage:
    topic: str
    type_name: str
    log_time_ns: int
    data: bytes


class BagReader:
    """A bag as rosbag2 lays it out: metadata.yaml and one MCAP file."""

    def __init__(self, path: Path) -> None:
        if not path.is_dir():
            raise BagError(f"{path}: no such bag directory: give a directory with metadata.yaml and a .mcap file")
        self.path = path
        self.info = read_metadata(path)
        self.files = [path / name for name in self.info["relative_file_paths"]]
        missing = [f.name for f in self.files if not f.exists()]
        if missing:
            raise BagError(f"{path}: the bag's file {missing[0]} is missing")

    @property
    def topics(self) -> dict[str, dict[str, Any]]:
        """Topic name -> its metadata.yaml topic_metadata (type, QoS profiles, hash) and message_count."""
        return {
            t["topic_metadata"]["name"]: {**t["topic_metadata"], "message_count": t["message_count"]}
            for t in self.info["topics_with_message_count"]
        }

    @property
    def custom_data(self) -> dict[str, str]:
        return dict(self.info.get("custom_data") or {})

    def messages(self, topics: set[str] | None = None) -> Iterator[BagMessage]:
        """Every message (of the topics asked for), in log-time order across the bag's files."""
        yield from heapq.merge(*(self._file_messages(f, topics) for f in self.files), key=lambda m: m.log_time_ns)

    def _file_messages(self, path: Path, topics: set[str] | None) -> Iterator[BagMessage]:
        try:
            with path.open("rb") as stream:
                reader = make_reader(stream)
                for schema, channel, message in reader.iter_messages(topics=sorted(topics) if topics else None):
                    name = schema.name if schema else ""
                    yield BagMessage(channel.topic, name, message.log_time, message.data)
        except (McapError, ValueError, EOFError, OSError, struct.error) as error:
            raise BagError(
                f"{path}: unreadable ({type(error).__name__}: {error}): if the recording was "
                f"interrupted, run scara-cpa bag recover {self.path}"
            ) from None
