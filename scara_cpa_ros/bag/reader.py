"""Reading a rosbag2 MCAP directory: its topics and messages, in log-time order, every chunk's CRC checked."""

from __future__ import annotations

import heapq
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from scara_cpa_ros.bag.mcap_records import FileRecords, read_records
from scara_cpa_ros.bag.metadata import read_metadata
from scara_cpa_ros.errors import BagError
from scara_cpa_ros.files import CALIBRATION_OUTPUT, note_kept


@dataclass(frozen=True)
class BagMessage:
    topic: str
    type_name: str
    log_time_ns: int
    data: bytes


def file_messages(records: FileRecords) -> list[BagMessage]:
    """A file's messages with their topic and type, in log-time order."""
    messages = []
    for message in records.messages:
        topic_type = records.topic_type(message.channel_id)
        if topic_type is not None:
            messages.append(BagMessage(*topic_type, message.log_time, message.data))
    return sorted(messages, key=lambda m: m.log_time_ns)


def side_files(bag: Path) -> tuple[Path, Path]:
    """The files a campaign writes beside its bag, which a report reads where the bag lacks them: its
    calibration, and its pose test's document."""
    return bag.parent / f"{bag.name}.calibration.yaml", bag.parent / f"{bag.name}.verification.json"


def keep_bag(bag: Path) -> None:
    """The bag's own files and its side files are never an output of a command that reads it (files.note_kept),
    but for a calibration onto its calibration beside it."""
    calibration, verification = side_files(bag)
    inside = sorted(bag.iterdir()) if bag.is_dir() else []
    note_kept([verification, *inside], f"the bag {bag}'s files")
    note_kept([calibration], f"the bag {bag}'s files (it takes a calibration alone)", CALIBRATION_OUTPUT)


class BagReader:
    """A bag as rosbag2 lays it out: metadata.yaml and its MCAP files, each read and checked whole
    when the bag is opened (a damaged bag is refused before anything is done with it)."""

    def __init__(self, path: Path) -> None:
        if not path.is_dir():
            raise BagError(f"{path}: no such bag directory: give a directory with metadata.yaml and a .mcap file")
        self.path = path
        keep_bag(path)
        self.info = read_metadata(path)
        self.files = [path / name for name in self.info["relative_file_paths"]]
        missing = [f.name for f in self.files if not f.exists()]
        if missing:
            raise BagError(f"{path}: the bag's file {missing[0]} is missing")
        self._messages = []
        for file in self.files:
            records = read_records(file)
            records.check_intact(path)
            self._messages.append(file_messages(records))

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
        selected = [[m for m in file if topics is None or m.topic in topics] for file in self._messages]
        yield from heapq.merge(*selected, key=lambda m: m.log_time_ns)
