"""A rosbag2 directory with MCAP storage, written as messages arrive and flushed often."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from scara_cpa_ros.bag.mcap_file import McapFile
from scara_cpa_ros.bag.mcap_records import read_records
from scara_cpa_ros.bag.metadata import BagSummary, FileSummary, TopicRecord, write_metadata
from scara_cpa_ros.bag.recover import bag_files, complete_file, needs_recovery, summarize
from scara_cpa_ros.bag.types import type_hash
from scara_cpa_ros.errors import BagError

# Flushed at least this often: a killed recording loses at most this much.
FLUSH_PERIOD_S = 0.5


class BagWriter:
    """Writes serialized (CDR) messages into a bag directory, and metadata.yaml on close.

    Until close, each MCAP file holds every flushed chunk; `scara-cpa bag recover` rebuilds the
    rest, as `ros2 bag reindex` would. With resume, an existing bag of the same name is continued:
    its interrupted file is completed (the original kept as .interrupted) and a new file follows.
    """

    def __init__(self, path: Path, custom_data: dict[str, str] | None = None, resume: bool = False) -> None:
        self.path = path
        self.summary = BagSummary(custom_data=dict(custom_data or {}))
        earlier = bag_files(path)
        if path.exists() and not (resume and earlier):
            raise BagError(f"{path} exists: choose another bag name; a recording never replaces one")
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise BagError(f"{path}: cannot create the bag ({error.strerror}): choose a writable place") from None
        self.dropped_on_resume = 0
        """Messages of corrupt chunks left out of the earlier files when they were completed."""
        for file in earlier:
            records = read_records(file)
            if needs_recovery(records):
                self.dropped_on_resume += records.dropped
                records = complete_file(records)
            summarize(records, self.summary)
        name = f"{path.name}.mcap" if not earlier else f"{path.name}_{len(earlier)}.mcap"
        self._file = McapFile(path / name, custom_data)
        self.summary.files.append(FileSummary(name))
        self._topics: dict[str, TopicRecord] = {t.name: t for t in self.summary.topics}
        self._open: set[str] = set()
        self._last_flush = time.monotonic()
        self._closed = False

    @property
    def topics(self) -> list[str]:
        return list(self._open)

    def add_topic(self, name: str, type_name: str, offered_qos: list[dict[str, Any]]) -> None:
        self._file.add_topic(name, type_name, offered_qos)
        self._open.add(name)
        if name not in self._topics:
            self._topics[name] = TopicRecord(name, type_name, type_hash(type_name), offered_qos)
            self.summary.topics.append(self._topics[name])

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int | None = None) -> None:
        self._file.write(topic, log_time_ns, data, publish_time_ns)
        self.summary.count(log_time_ns, self._topics[topic])
        if time.monotonic() - self._last_flush > FLUSH_PERIOD_S:
            self.flush()

    def flush(self) -> None:
        """Ends the chunk in progress and pushes it to the disk."""
        self._file.flush()
        self._last_flush = time.monotonic()

    def close(self) -> None:
        """Finishes the MCAP file (summary and index) and writes metadata.yaml."""
        if self._closed:
            return
        self._closed = True
        try:
            self._file.close()
        except OSError as error:
            raise BagError(
                f"{self.path}: cannot finish the bag ({error.strerror}): free space, then run "
                f"scara-cpa bag recover {self.path}"
            ) from None
        write_metadata(self.path, self.summary)
