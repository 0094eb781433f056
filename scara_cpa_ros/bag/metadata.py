"""rosbag2's metadata.yaml (version 9, as Jazzy writes and `ros2 bag info` reads) for one MCAP file."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from scara_cpa_ros.errors import BagError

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
class BagSummary:
    file_name: str
    topics: list[TopicRecord] = field(default_factory=list)
    start_ns: int | None = None
    end_ns: int | None = None
    custom_data: dict[str, str] = field(default_factory=dict)

    def count(self, log_time_ns: int, topic: TopicRecord) -> None:
        topic.message_count += 1
        self.start_ns = log_time_ns if self.start_ns is None else min(self.start_ns, log_time_ns)
        self.end_ns = log_time_ns if self.end_ns is None else max(self.end_ns, log_time_ns)


def metadata_document(summary: BagSummary) -> dict[str, Any]:
    start = summary.start_ns or 0
    duration = (summary.end_ns or start) - start
    count = sum(t.message_count for t in summary.topics)
    return {
        "rosbag2_bagfile_information": {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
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
            "relative_file_paths": [summary.file_name],
            "files": [
                {
                    "path": summary.file_name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": count,
                }
            ],
            "custom_data": summary.custom_data or None,
            "ros_distro": ROS_DISTRO,
        }
    }


def write_metadata(directory: Path, summary: BagSummary) -> None:
    """Writes metadata.yaml whole (temporary file, then rename)."""
    temporary = directory / "metadata.yaml.tmp"
    try:
        temporary.write_text(yaml.safe_dump(metadata_document(summary), sort_keys=False), encoding="utf-8")
        os.replace(temporary, directory / "metadata.yaml")
    except OSError as error:
        raise BagError(f"{directory}: cannot write metadata.yaml ({error.strerror}): free space, then run "
                       f"scara-cpa bag recover {directory}") from None  # fmt: skip


def read_metadata(directory: Path) -> dict[str, Any]:
    path = directory / "metadata.yaml"
    if not path.exists():
        raise BagError(
            f"{directory}: no metadata.yaml (the recording was interrupted?): run scara-cpa bag recover {directory}"
        )
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
        info = document["rosbag2_bagfile_information"]
        files = info["relative_file_paths"]
    except (OSError, yaml.YAMLError, TypeError, KeyError):
        raise BagError(f"{path}: not a rosbag2 metadata file: run scara-cpa bag recover {directory}") from None
    if info.get("storage_identifier") != "mcap" or len(files) != 1:
        storage = info.get("storage_identifier")
        raise BagError(f"{directory}: only single-file MCAP bags are read here (storage {storage!r})")
    return info
