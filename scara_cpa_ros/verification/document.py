"""The verification document (msg_docs/verification.md): one typed structure, its encoder and its decoder,
and the table a person reads of it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from scara_cpa_ros.errors import VerificationFileError
from scara_cpa_ros.fields import Fields, is_count, is_number
from scara_cpa_ros.verification.procedure import PASSES, REPORTED

Position = tuple[float, ...]
"""A position in the base frame, m: (x, y, z), or (x, y) for a barycentre in the plane of AP."""


@dataclass(frozen=True)
class PassFigures:
    """One position's ISO 9283 figures in one pass (`before`: nominal commands; `after`: compensated)."""

    ap_mm: float
    rp_mm: float
    overshoot_mm: float | None
    stabilization_time_s: float | None
    """In s of the robot's clock."""
    barycentre_base_m: Position | None
    attained_base_m: tuple[Position, ...]
    streamed_cycles: int | None
    unsettled_cycles: int | None
    height_error_mm: float | None = None
    """Plane xy only: mean attained height minus the commanded one."""


@dataclass(frozen=True)
class PositionFigures:
    name: str
    commanded_base_m: Position
    before: PassFigures | None
    after: PassFigures | None

    def figures(self, reported: str) -> PassFigures | None:
        """`before` or `after`."""
        return self.before if reported == "before" else self.after


@dataclass(frozen=True)
class ApproachRecord:
    """One measured stop: its pass, position and cycle (0: the lead-in), and its two stamps, ns."""

    pass_name: str
    position: str
    cycle: int
    command_stamp_ns: int
    reading_stamp_ns: int


@dataclass(frozen=True)
class VerificationDocument:
    standard: str
    cycles: int
    stream_cycles: int
    band_mm: float
    plane: str
    """`xy` (AP and RP in the base plane) or `xyz`."""
    positions: tuple[PositionFigures, ...]
    approaches: tuple[ApproachRecord, ...]
    robot: str = ""
    time_scale: float = 1.0

    @property
    def planar(self) -> bool:
        return self.plane == "xy"

    def encode(self) -> dict[str, Any]:
        """The document as JSON holds it."""
        return {
            "standard": self.standard,
            "cycles": self.cycles,
            "stream_cycles": self.stream_cycles,
            "band_mm": self.band_mm,
            "plane": self.plane,
            "positions": [_encode_position(p) for p in self.positions],
            "approaches": [
                {
                    "pass": a.pass_name,
                    "position": a.position,
                    "cycle": a.cycle,
                    "command_stamp_ns": a.command_stamp_ns,
                    "reading_stamp_ns": a.reading_stamp_ns,
                }
                for a in self.approaches
            ],
            "robot": self.robot,
            "time_scale": self.time_scale,
        }

    @classmethod
    def decode(cls, document: Any, where: str) -> VerificationDocument:
        """The document read from JSON (`where` names the file or topic): every field a reader takes, each of
        its type, every position's cycles all there; a VerificationFileError names what is not."""
        fields = Fields(document, where, VerificationFileError, _HINT)
        if not isinstance(document, dict):
            raise fields.refuse(f"not a verification document (not a JSON object): {_HINT}")
        return _decode(fields)


def _encode_figures(figures: PassFigures) -> dict[str, Any]:
    out: dict[str, Any] = {
        "ap_mm": figures.ap_mm,
        "rp_mm": figures.rp_mm,
        "overshoot_mm": figures.overshoot_mm,
        "stabilization_time_s": figures.stabilization_time_s,
        "barycentre_base_m": None if figures.barycentre_base_m is None else list(figures.barycentre_base_m),
        "attained_base_m": [list(p) for p in figures.attained_base_m],
        "streamed_cycles": figures.streamed_cycles,
        "unsettled_cycles": figures.unsettled_cycles,
    }
    if figures.height_error_mm is not None:
        out["height_error_mm"] = figures.height_error_mm
    return out


def _encode_position(position: PositionFigures) -> dict[str, Any]:
    out: dict[str, Any] = {"name": position.name, "commanded_base_m": list(position.commanded_base_m)}
    for reported in REPORTED.values():
        figures = position.figures(reported)
        if figures is not None:
            out[reported] = _encode_figures(figures)
    return out


_HINT = "see msg_docs/verification.md"


def _position(value: object, sizes: Sequence[int]) -> Position | None:
    if isinstance(value, list) and len(value) in sizes and all(map(is_number, value)):
        return tuple(float(v) for v in value)
    return None


def _decode_figures(fields: Fields, figures: object, cycles: int, field: str) -> PassFigures:
    figures = fields.mapping(figures, field)
    ap, rp = (fields.number(figures.get(key), f"{field}.{key}") for key in ("ap_mm", "rp_mm"))
    attained = figures.get("attained_base_m")
    if not isinstance(attained, list) or len(attained) != cycles:
        raise fields.refuse(f"{field}.attained_base_m is not {cycles} positions, one a cycle: {_HINT}")
    points = [_position(p, (3,)) for p in attained]
    if any(p is None for p in points):
        raise fields.refuse(f"{field}.attained_base_m has a position that is not 3 numbers: {_HINT}")
    barycentre = figures.get("barycentre_base_m")
    if barycentre is not None and _position(barycentre, (2, 3)) is None:
        raise fields.refuse(f"{field}.barycentre_base_m is not 2 or 3 numbers: {_HINT}")
    return PassFigures(
        ap,
        rp,
        fields.optional_number(figures.get("overshoot_mm"), f"{field}.overshoot_mm"),
        fields.optional_number(figures.get("stabilization_time_s"), f"{field}.stabilization_time_s"),
        None if barycentre is None else _position(barycentre, (2, 3)),
        tuple(p for p in points if p is not None),
        fields.optional_count(figures.get("streamed_cycles"), f"{field}.streamed_cycles"),
        fields.optional_count(figures.get("unsettled_cycles"), f"{field}.unsettled_cycles"),
        fields.optional_number(figures.get("height_error_mm"), f"{field}.height_error_mm"),
    )


def _decode_position(fields: Fields, k: int, entry: object, cycles: int) -> PositionFigures:
    field = f"positions[{k}]"
    entry = fields.mapping(entry, field)
    if not isinstance(entry.get("name"), str):
        raise fields.refuse(f"{field} has no name: {_HINT}")
    commanded = _position(entry.get("commanded_base_m"), (3,))
    if commanded is None:
        raise fields.refuse(f"{field}.commanded_base_m is not 3 numbers: {_HINT}")
    reported = {
        name: _decode_figures(fields, entry[name], cycles, f"{field}.{name}") if name in entry else None
        for name in REPORTED.values()
    }
    return PositionFigures(entry["name"], commanded, reported["before"], reported["after"])


def _decode(fields: Fields) -> VerificationDocument:
    document = fields.document
    standard = document.get("standard")
    if not isinstance(standard, str):
        raise fields.refuse(f"standard is missing or not text: {_HINT}")
    cycles = document.get("cycles")
    if not is_count(cycles) or cycles < 2:
        raise fields.refuse(f"cycles is {cycles!r}, not a whole number of 2 or more: {_HINT}")
    stream_cycles = document.get("stream_cycles")
    if not is_count(stream_cycles) or stream_cycles > cycles:
        raise fields.refuse(f"stream_cycles is {stream_cycles!r}, not a whole number from 0 to cycles: {_HINT}")
    band = fields.number(document.get("band_mm"), "band_mm")
    time_scale = fields.number(document.get("time_scale", 1.0), "time_scale")
    if band <= 0 or time_scale <= 0:
        raise fields.refuse(f"band_mm and time_scale must be positive: {_HINT}")
    robot = fields.text("robot")
    if document.get("plane") not in ("xy", "xyz"):
        raise fields.refuse(f"plane is {document.get('plane')!r}, neither xy nor xyz: {_HINT}")
    entries = document.get("positions")
    if not isinstance(entries, list) or not entries:
        raise fields.refuse(f"positions is no list of positions: {_HINT}")
    positions = tuple(_decode_position(fields, k, entry, cycles) for k, entry in enumerate(entries, start=1))
    names = [p.name for p in positions]
    approaches = document.get("approaches")
    if not isinstance(approaches, list):
        raise fields.refuse(f"approaches is no list: {_HINT}")
    records = []
    for k, a in enumerate(approaches, start=1):
        if not (isinstance(a, dict) and a.get("pass") in PASSES and a.get("position") in names
                and is_count(a.get("cycle")) and a["cycle"] <= cycles
                and is_count(a.get("command_stamp_ns")) and is_count(a.get("reading_stamp_ns"))):  # fmt: skip
            raise fields.refuse(
                f"approaches[{k}] is not a pass, a position, a cycle from 0 to cycles and two stamps in ns: {_HINT}"
            )
        records.append(ApproachRecord(a["pass"], a["position"], a["cycle"], a["command_stamp_ns"],
                                      a["reading_stamp_ns"]))  # fmt: skip
    return VerificationDocument(standard, cycles, stream_cycles, band, document["plane"], positions, tuple(records),
                                robot, time_scale)  # fmt: skip


def summary_table(document: VerificationDocument) -> str:
    """The document as a person reads it: one line per position, before and after, mm and s."""

    def cell(figures: PassFigures | None, key: str, digits: int) -> str:
        value = None if figures is None else getattr(figures, key)
        return "-" if value is None else f"{value:.{digits}f}"

    plane = "in the base plane (x, y)" if document.planar else "in x, y, z"
    lines = [
        f"{document.standard} pose test, {document.cycles} cycles, AP and RP {plane}; before = nominal "
        "commands, after = through the compensator",
        f"{'':<4} {'AP mm':>17} {'RP mm':>17} {'overshoot mm':>17} {'stab. time s':>17}",
        f"{'':<4}" + f" {'before':>8} {'after':>8}" * 4,
    ]
    for entry in document.positions:
        row = f"{entry.name:<4}"
        for key, digits in (("ap_mm", 4), ("rp_mm", 4), ("overshoot_mm", 4), ("stabilization_time_s", 3)):
            row += f" {cell(entry.before, key, digits):>8} {cell(entry.after, key, digits):>8}"
        lines.append(row)
    return "\n".join(lines)
