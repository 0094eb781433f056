"""Interrupted or damaged recordings: every complete, intact record of an MCAP file, made a complete file again."""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from scara_cpa_ros.bag.mcap_file import McapFile
from scara_cpa_ros.bag.mcap_records import FileRecords, read_records
from scara_cpa_ros.bag.metadata import BagSummary, FileSummary, TopicRecord, write_metadata
from scara_cpa_ros.bag.reader import BagMessage, file_messages
from scara_cpa_ros.bag.types import type_hash
from scara_cpa_ros.errors import BagError, NothingRecordedError
from scara_cpa_ros.files import load_yaml


def needs_recovery(records: FileRecords) -> bool:
    """Whether a file must be rewritten: it does not end with its summary, or a chunk is corrupt."""
    return not records.complete or bool(records.corrupt)


def summarize(records: FileRecords, summary: BagSummary) -> dict[str, str]:
    """Adds a file's topics and message counts to `summary`; returns the file's custom data."""
    topics = {t.name: t for t in summary.topics}
    for channel in records.channels.values():
        schema = records.schemas.get(channel.schema_id)
        if schema is not None and channel.topic not in topics:
            offered = load_yaml(channel.metadata.get("offered_qos_profiles", "[]")) or []
            # A type this tool does not know keeps the hash its writer gave, or none.
            known = channel.metadata.get("topic_type_hash", "")
            try:
                known = type_hash(schema.name)
            except BagError:
                pass
            topics[channel.topic] = TopicRecord(channel.topic, schema.name, known, offered)
            summary.topics.append(topics[channel.topic])
    summary.files.append(FileSummary(records.path.name))
    for message in records.messages:
        found = records.channels.get(message.channel_id)
        if found is not None and found.topic in topics:
            summary.count(message.log_time, topics[found.topic])
    return records.custom_data


def complete_file(records: FileRecords) -> FileRecords:
    """Rewrites a file from its complete, intact records (the corrupt chunks left out); the original
    is kept as .interrupted. Returns the records of the rewritten file."""
    mcap_path = records.path
    kept = mcap_path.with_name(mcap_path.name + ".interrupted")
    if kept.exists():
        raise BagError(f"{mcap_path.parent}: already recovered ({kept.name} is there): the bag is complete")
    if not records.channels:
        raise NothingRecordedError(f"{mcap_path}: no complete record in the file: nothing can be recovered")
    staging = mcap_path.with_name(f".{mcap_path.name}.recovering")
    staging.unlink(missing_ok=True)
    with McapFile(staging, records.custom_data) as rewritten:
        for channel in records.channels.values():
            schema = records.schemas.get(channel.schema_id)
            if schema is not None:
                offered = load_yaml(channel.metadata.get("offered_qos_profiles", "[]")) or []
                rewritten.add_topic(channel.topic, schema.name, offered)
        for message in sorted(records.messages, key=lambda m: m.log_time):
            topic_type = records.topic_type(message.channel_id)
            if topic_type is not None:
                rewritten.write(topic_type[0], message.log_time, message.data, message.publish_time)
    os.replace(mcap_path, kept)
    os.replace(staging, mcap_path)
    return read_records(mcap_path)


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
    dropped: int
    """Messages of the corrupt chunks left out."""
    corrupt_chunks: int


def recover_bag(path: Path) -> Recovery:
    """Completes every interrupted file of the bag, leaving out the chunks whose CRC does not hold,
    and writes metadata.yaml (as ros2 bag reindex)."""
    files = bag_files(path)
    if not files:
        raise NothingRecordedError(f"{path}: no .mcap file to recover: give the bag directory the recorder wrote")
    records = [read_records(f) for f in files]
    damaged = [r for r in records if needs_recovery(r)]
    if not damaged and (path / "metadata.yaml").exists():
        raise BagError(f"{path}: the bag is complete: nothing to recover")
    dropped = sum(r.dropped for r in damaged)
    corrupt_chunks = sum(len(r.corrupt) for r in damaged)
    rewritten = {r.path: complete_file(r) for r in damaged}
    summary = BagSummary()
    for file_records in records:
        summary.custom_data |= summarize(rewritten.get(file_records.path, file_records), summary)
    write_metadata(path, summary)
    kept = [r.path.with_name(r.path.name + ".interrupted") for r in damaged]
    return Recovery(summary.message_count, summary.end_ns, kept, dropped, corrupt_chunks)


def recorded_messages(path: Path) -> Iterator[BagMessage]:
    """Every complete record of every file, even of a bag still being recorded, in log-time order;
    a corrupt chunk is a BagError (a recording cut short is not)."""
    messages = []
    for file in bag_files(path):
        records = read_records(file)
        records.check_intact(path, in_progress=True)
        messages += file_messages(records)
    yield from sorted(messages, key=lambda m: m.log_time_ns)
