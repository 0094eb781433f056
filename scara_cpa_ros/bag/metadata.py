"""rosbag2's metadata.yaml (version 9, as Jazzy writes and `ros2 bag info` reads) for MCAP files."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from scara_cpa_ros.errors import BagError
from scara_cpa_ros.files import load_yaml, read_text, write_atomically

METADATA_VERSION = 9
ROS_DISTRO = "jazzy"


@dataclass
class TopicRecord:
    name: str
    type: str
    """e.g. geometry_msgs/msg/PointStamped."""
    type_hash: str
    """RIHS01_... of the type."""
    offered_qos: list[dict[str, Any]]
    """The publishers' QoS profiles, in metadata version 9's layout."""
    message_count: int = 0


@dataclass
class FileSummary:
    name: str
    start_ns: int | None = None
    end_ns: int | None = None
    message_count: int = 0


@dataclass
class BagSummary:
    """Topics and counts of a bag's files (a recording resumed after a restart has several)."""

    topics: list[TopicRecord] = field(default_factory=list)
    files: list[FileSummary] = field(default_factory=list)
    custom_data: dict[str, str] = field(default_factory=dict)

    def count(self, log_time_ns: int, topic: TopicRecord) -> None:
        topic.message_count += 1
        file = self.files[-1]
        file.message_count += 1
        file.start_ns = log_time_ns if file.start_ns is None else min(file.start_ns, log_time_ns)
        file.end_ns = log_time_ns if file.end_ns is None else max(file.end_ns, log_time_ns)

    @property
    def message_count(self) -> int:
        return sum(f.message_count for f in self.files)

    @property
    def start_ns(self) -> int | None:
        return min((f.start_ns for f in self.files if f.start_ns is not None), default=None)

    @property
    def end_ns(self) -> int | None:
        return max((f.end_ns for f in self.files if f.end_ns is not None), default=None)


def _span(start: int | None, end: int | None) -> tuple[dict[str, int], dict[str, int]]:
    start = start or 0
    return {"nanoseconds_since_epoch": start}, {"nanoseconds": (end or start) - start}


def metadata_document(summary: BagSummary) -> dict[str, Any]:
    starting, duration = _span(summary.start_ns, summary.end_ns)
    return {
        "rosbag2_bagfile_information": {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": duration,
            "starting_time": starting,
            "message_count": summary.message_count,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": t.name,
                        "type": t.type,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": t.offered_qos,
                        "type_description_hash": t.type_hash,
                    },
                    "message_count": t.message_count,
                }
                for t in summary.topics
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [f.name for f in summary.files],
            "files": [
                {
                    "path": f.name,
                    "starting_time": _span(f.start_ns, f.end_ns)[0],
                    "duration": _span(f.start_ns, f.end_ns)[1],
                    "message_count": f.message_count,
                }
                for f in summary.files
            ],
            "custom_data": summary.custom_data or None,
            "ros_distro": ROS_DISTRO,
        }
    }


def write_metadata(directory: Path, summary: BagSummary) -> None:
    """Writes metadata.yaml whole (temporary file, then rename)."""
    try:
        write_atomically(directory / "metadata.yaml", yaml.safe_dump(metadata_document(summary), sort_keys=False))
    except OSError as error:
        raise BagError(
            f"{directory}: cannot write metadata.yaml ({error.strerror}): free space, then run "
            f"scara-cpa bag recover {directory}"
        ) from None


def read_metadata(directory: Path) -> dict[str, Any]:
    path = directory / "metadata.yaml"
    if not path.exists():
        raise BagError(
            f"{directory}: no metadata.yaml (the recording was interrupted?): run scara-cpa bag recover {directory}"
        )
    try:
        document = load_yaml(read_text(path))
        info = document["rosbag2_bagfile_information"]
        files = info["relative_file_paths"]
    except (OSError, yaml.YAMLError, TypeError, KeyError):
        raise BagError(f"{path}: not a rosbag2 metadata file: run scara-cpa bag recover {directory}") from None
    if info.get("storage_identifier") != "mcap" or not files:
        storage = info.get("storage_identifier")
        raise BagError(f"{directory}: only MCAP bags are read here (storage {storage!r})")
    read: dict[str, Any] = info
    return read
