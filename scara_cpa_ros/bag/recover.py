"""Interrupted recordings: every complete record of an MCAP file, made a complete file again."""

from __future__ import annotations

import os
import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from scara_cpa_ros.bag.mcap_file import CUSTOM_DATA_RECORD, McapFile
from scara_cpa_ros.bag.metadata import BagSummary, FileSummary, TopicRecord, write_metadata
from scara_cpa_ros.bag.reader import BagMessage
from scara_cpa_ros.bag.types import type_hash
from scara_cpa_ros.errors import BagError


@dataclass
class Salvage:
    """What an MCAP file holds up to its first incomplete record."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    custom_data: dict[str, str] = field(default_factory=dict)

    def topic_type(self, channel_id: int) -> tuple[str, str] | None:
        channel = self.channels.get(channel_id)
        schema = self.schemas.get(channel.schema_id) if channel else None
        return (channel.topic, schema.name) if channel and schema else None


def salvage(mcap_path: Path) -> Salvage:
    found = Salvage()
    with mcap_path.open("rb") as stream:
        try:
            for record in StreamReader(stream, emit_chunks=False).records:
                if isinstance(record, Metadata) and record.name == CUSTOM_DATA_RECORD:
                    found.custom_data = dict(record.metadata)
                elif isinstance(record, Schema):
                    found.schemas[record.id] = record
                elif isinstance(record, Channel):
                    found.channels[record.id] = record
                elif isinstance(record, Message):
                    found.messages.append(record)
        except (McapError, EOFError, ValueError, OSError, struct.error):
            pass  # the file ends mid-record: everything before it is kept
    return found


def is_complete(mcap_path: Path) -> bool:
    """Whether the file ends with its summary (the writer finished it)."""
    try:
        with mcap_path.open("rb") as stream:
            return make_reader(stream).get_summary() is not None
    except (McapError, EOFError, ValueError, OSError, struct.error):
        return False


def summarize(mcap_path: Path, summary: BagSummary) -> dict[str, str]:
    """Adds a file's topics and message counts to `summary`; returns the file's custom data."""
    found = salvage(mcap_path)
    topics = {t.name: t for t in summary.topics}
    for channel in found.channels.values():
        schema = found.schemas.get(channel.schema_id)
        if schema is not None and channel.topic not in topics:
            offered = yaml.safe_load(channel.metadata.get("offered_qos_profiles", "[]")) or []
            # A type this tool does not know keeps the hash its writer gave, or none.
            known = channel.metadata.get("topic_type_hash", "")
            try:
                known = type_hash(schema.name)
            except BagError:
                pass
            topics[channel.topic] = TopicRecord(channel.topic, schema.name, known, offered)
            summary.topics.append(topics[channel.topic])
    file = FileSummary(mcap_path.name)
    summary.files.append(file)
    for message in found.messages:
        channel = found.channels.get(message.channel_id)
        if channel is not None and channel.topic in topics:
            summary.count(message.log_time, topics[channel.topic])
    return found.custom_data


def complete_file(mcap_path: Path) -> None:
    """Rewrites an interrupted file from its complete records; the original is kept as .interrupted."""
    kept = mcap_path.with_name(mcap_path.name + ".interrupted")
    if kept.exists():
        raise BagError(f"{mcap_path.parent}: already recovered ({kept.name} is there): the bag is complete")
    found = salvage(mcap_path)
    if not found.channels:
        raise BagError(f"{mcap_path}: no complete record in the file: nothing can be recovered")
    staging = mcap_path.with_name(f".{mcap_path.name}.recovering")
    staging.unlink(missing_ok=True)
    with McapFile(staging, found.custom_data) as rewritten:
        for channel in found.channels.values():
            schema = found.schemas.get(channel.schema_id)
            if schema is not None:
                offered = yaml.safe_load(channel.metadata.get("offered_qos_profiles", "[]")) or []
                rewritten.add_topic(channel.topic, schema.name, offered)
        for message in sorted(found.messages, key=lambda m: m.log_time):
            topic_type = found.topic_type(message.channel_id)
            if topic_type is not None:
                rewritten.write(topic_type[0], message.log_time, message.data, message.publish_time)
    os.replace(mcap_path, kept)
    os.replace(staging, mcap_path)


def bag_files(path: Path) -> list[Path]:
    """The bag's MCAP files in recording order (name, then name_1, name_2, ...)."""
    files = list(path.glob("*.mcap")) if path.is_dir() else []

    def order(file: Path) -> int:
        suffix = file.stem.rsplit("_", 1)[-1]
        return int(suffix) if file.stem != path.name and suffix.isdigit() else 0

    return sorted(files, key=order)


@dataclass(frozen=True)
class Recovery:
    messages: int
    last_log_time_ns: int | None
    recovered_files: list[Path]


def recover_bag(path: Path) -> Recovery:
    """Completes every interrupted file of the bag and writes metadata.yaml (as ros2 bag reindex)."""
    files = bag_files(path)
    if not files:
        raise BagError(f"{path}: no .mcap file to recover: give the bag directory the recorder wrote")
    interrupted = [f for f in files if not is_complete(f)]
    if not interrupted and (path / "metadata.yaml").exists():
        raise BagError(f"{path}: the bag is complete: nothing to recover")
    for file in interrupted:
        complete_file(file)
    summary = BagSummary()
    for file in files:
        summary.custom_data |= summarize(file, summary)
    write_metadata(path, summary)
    return Recovery(summary.message_count, summary.end_ns, [f.with_name(f.name + ".interrupted") for f in interrupted])


def recorded_messages(path: Path) -> Iterator[BagMessage]:
    """Every complete record of every file, even of a bag still being recorded, in log-time order."""
    messages = []
    for file in bag_files(path):
        found = salvage(file)
        for message in found.messages:
            topic_type = found.topic_type(message.channel_id)
            if topic_type is not None:
                messages.append(BagMessage(*topic_type, message.log_time, message.data))
    yield from sorted(messages, key=lambda m: m.log_time_ns)
