"""Every record of one MCAP file, in file order, with each chunk's CRC checked: what every bag read uses."""

from __future__ import annotations

import struct
from dataclasses import dataclass, field, replace
from pathlib import Path

from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, DataEnd, Footer, Message, MessageIndex, Metadata, Schema, Statistics
from mcap.stream_reader import StreamReader, breakup_chunk
from zstandard import ZstdError

from scara_cpa_ros.bag.mcap_file import CUSTOM_DATA_RECORD
from scara_cpa_ros.errors import BagError
from scara_cpa_ros.files import note_read

_MAGIC_SIZE = 8
# What damaged bytes raise in mcap's reader and its codecs.
_DAMAGE = (McapError, ZstdError, EOFError, ValueError, OSError, struct.error, MemoryError)


@dataclass(frozen=True)
class CorruptChunk:
    offset: int
    """Byte offset of the chunk record in its file."""
    messages: int | None
    """How many messages it held, from the message indexes after it (None where there are none)."""


@dataclass
class FileRecords:
    """What an MCAP file holds, up to its end or its first incomplete record."""

    path: Path
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    custom_data: dict[str, str] = field(default_factory=dict)
    corrupt: list[CorruptChunk] = field(default_factory=list)
    complete: bool = False
    """Whether the file ends with its footer (the writer finished it)."""
    unreadable_at: int | None = None
    """Where the records stop being readable, when the file does not end with its footer."""
    summary_message_count: int | None = None

    def topic_type(self, channel_id: int) -> tuple[str, str] | None:
        channel = self.channels.get(channel_id)
        schema = self.schemas.get(channel.schema_id) if channel else None
        return (channel.topic, schema.name) if channel and schema else None

    @property
    def dropped(self) -> int:
        """Messages in corrupt chunks (those whose count is known)."""
        return sum(c.messages or 0 for c in self.corrupt)

    def check_intact(self, bag: Path, in_progress: bool = False) -> None:
        """Raises a BagError naming the first damage: a corrupt chunk, a file cut short (unless
        in_progress: a recording under way ends mid-record), or a summary that disagrees."""
        if self.corrupt:
            held = f" holding {self.corrupt[0].messages} messages" if self.corrupt[0].messages else ""
            raise BagError(
                f"{self.path}: the chunk at byte {self.corrupt[0].offset}{held} is corrupt (its CRC does not hold): "
                f"run scara-cpa bag recover {bag} to keep the intact chunks"
            )
        if not self.complete and not in_progress:
            raise BagError(
                f"{self.path}: unreadable from byte {self.unreadable_at} (the recording was interrupted?): "
                f"run scara-cpa bag recover {bag}"
            )
        if self.summary_message_count is not None and self.summary_message_count != len(self.messages):
            raise BagError(
                f"{self.path}: its summary counts {self.summary_message_count} messages, its chunks hold "
                f"{len(self.messages)}: the file is corrupt; run scara-cpa bag recover {bag}"
            )


def read_records(path: Path) -> FileRecords:
    """Reads the file record by record; a chunk whose CRC does not hold, or that does not decompress,
    is kept out and listed in `corrupt`, and the reading goes on after it."""
    found = FileRecords(path)
    try:
        stream = path.open("rb")
    except OSError as error:
        raise BagError(f"{path}: cannot be read ({error.strerror})") from None
    note_read(path)
    with stream:
        start = _MAGIC_SIZE
        after_corrupt = False  # the message indexes that follow a chunk say what it held
        in_summary = False  # the summary repeats schemas and channels, with no CRC read here: not used
        try:
            for record in StreamReader(stream, emit_chunks=True).records:
                end = stream.tell()
                in_summary = in_summary or isinstance(record, DataEnd)
                if in_summary:
                    if isinstance(record, Statistics):
                        found.summary_message_count = record.message_count
                elif isinstance(record, Chunk):
                    try:
                        inner = breakup_chunk(record, validate_crc=True)
                        after_corrupt = False
                    except _DAMAGE:
                        found.corrupt.append(CorruptChunk(start, None))
                        after_corrupt, inner = True, []
                    for inner_record in inner:
                        _take(found, inner_record)
                elif isinstance(record, MessageIndex) and after_corrupt:
                    chunk = found.corrupt[-1]
                    found.corrupt[-1] = replace(chunk, messages=(chunk.messages or 0) + len(record.records))
                else:
                    _take(found, record)
                found.complete = isinstance(record, Footer)
                start = end
        except _DAMAGE:
            found.complete = False
            found.unreadable_at = start
    return found


def _take(found: FileRecords, record: object) -> None:
    if isinstance(record, Schema):
        found.schemas[record.id] = record
    elif isinstance(record, Channel):
        found.channels[record.id] = record
    elif isinstance(record, Message):
        found.messages.append(record)
    elif isinstance(record, Metadata) and record.name == CUSTOM_DATA_RECORD:
        found.custom_data = dict(record.metadata)
