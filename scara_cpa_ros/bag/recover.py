"""Recovery of an interrupted recording: every complete chunk of the MCAP file, made a complete bag."""

from __future__ import annotations

import os
import struct
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.exceptions import McapError
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from scara_cpa_ros.bag.metadata import BagSummary, write_metadata
from scara_cpa_ros.bag.writer import CUSTOM_DATA_RECORD, BagWriter
from scara_cpa_ros.errors import BagError


@dataclass(frozen=True)
class Recovery:
    messages: int
    last_log_time_ns: int | None
    kept_original: Path | None


@dataclass
class _Salvage:
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    messages: list[Message]
    custom_data: dict[str, str]


def _salvage(mcap_path: Path) -> _Salvage:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    custom_data: dict[str, str] = {}
    with mcap_path.open("rb") as stream:
        try:
            for record in StreamReader(stream, emit_chunks=False).records:
                if isinstance(record, Metadata) and record.name == CUSTOM_DATA_RECORD:
                    custom_data = dict(record.metadata)
                elif isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append(record)
        except (McapError, EOFError, ValueError, OSError, struct.error):
            pass  # the file ends mid-record: everything before it is kept
    return _Salvage(schemas, channels, messages, custom_data)


def recover_bag(path: Path) -> Recovery:
    """Rewrites the bag's MCAP from its complete records and writes metadata.yaml.

    The interrupted file is kept beside it as `<name>.mcap.interrupted`; nothing is discarded.
    """
    candidates = sorted(path.glob("*.mcap")) if path.is_dir() else []
    if len(candidates) != 1:
        raise BagError(f"{path}: no single .mcap file to recover: give the bag directory the recorder wrote")
    mcap_path = candidates[0]
    kept = mcap_path.with_name(mcap_path.name + ".interrupted")
    if kept.exists():
        raise BagError(f"{path}: already recovered ({kept.name} is there): the bag is complete")
    salvage = _salvage(mcap_path)
    schemas, channels, messages = salvage.schemas, salvage.channels, salvage.messages
    if not channels:
        raise BagError(f"{mcap_path}: no complete record in the file: nothing can be recovered")
    staging = path.parent / f".{path.name}.recovering"
    if staging.exists():
        for leftover in staging.iterdir():
            leftover.unlink()
        staging.rmdir()
    writer = BagWriter(staging, salvage.custom_data)
    for channel in channels.values():
        schema = schemas.get(channel.schema_id)
        if schema is None:
            continue
        offered = yaml.safe_load(channel.metadata.get("offered_qos_profiles", "[]")) or []
        writer.add_topic(channel.topic, schema.name, offered)
    for message in sorted(messages, key=lambda m: m.log_time):
        channel = channels.get(message.channel_id)
        if channel is not None and channel.topic in writer.topics:
            writer.write(channel.topic, message.log_time, message.data, message.publish_time)
    writer.close()
    os.replace(mcap_path, kept)
    os.replace(staging / f"{staging.name}.mcap", mcap_path)
    summary: BagSummary = writer.summary
    summary.file_name = mcap_path.name
    write_metadata(path, summary)
    for leftover in staging.iterdir():
        leftover.unlink()
    staging.rmdir()
    last = max((m.log_time for m in messages), default=None)
    return Recovery(sum(t.message_count for t in summary.topics), last, kept)
