"""The verification document (msg_docs/verification.md): one typed structure, its encoder and its decoder,
and the table a person reads of it."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, TypeGuard

from scara_cpa_ros.errors import VerificationFileError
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
    def decode(cls, document: Any, where: object) -> VerificationDocument:
        """The document read from JSON (`where` names the file or topic): every field a reader takes, each of
        its type, every position's cycles all there; a VerificationFileError names what is not."""
        try:
            return _decode(document)
        except _DocumentError as problem:
            raise VerificationFileError(
                f"{where}: not a verification document ({problem}): see msg_docs/verification.md"
            ) from None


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


class _DocumentError(Exception):
    """What makes a document no verification document."""


def _number(value: object) -> TypeGuard[int | float]:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _integer(value: object) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


def _optional_number(figures: dict[str, Any], key: str) -> float | None:
    value = figures.get(key)
    if value is not None and not _number(value):
        raise _DocumentError(f"has a {key} that is not a number")
    return None if value is None else float(value)


def _optional_count(figures: dict[str, Any], key: str) -> int | None:
    value = figures.get(key)
    if value is not None and not (_integer(value) and value >= 0):
        raise _DocumentError(f"has a {key} that is not a count")
    return value


def _position(value: object, sizes: Sequence[int]) -> Position | None:
    if isinstance(value, list) and len(value) in sizes and all(map(_number, value)):
        return tuple(float(v) for v in value)
    return None


def _decode_figures(figures: object, cycles: int) -> PassFigures:
    if not isinstance(figures, dict):
        raise _DocumentError("is not an object")
    for key in ("ap_mm", "rp_mm"):
        if not _number(figures.get(key)):
            raise _DocumentError(f"has no number {key}")
    attained = figures.get("attained_base_m")
    if not isinstance(attained, list) or len(attained) != cycles:
        raise _DocumentError(f"has no attained_base_m of {cycles} positions")
    points = [_position(p, (3,)) for p in attained]
    barycentre = figures.get("barycentre_base_m")
    if barycentre is not None and _position(barycentre, (2, 3)) is None:
        raise _DocumentError("has a barycentre_base_m that is not 2 or 3 numbers")
    if any(p is None for p in points):
        raise _DocumentError("has an attained position that is not 3 numbers")
    return PassFigures(
        float(figures["ap_mm"]),
        float(figures["rp_mm"]),
        _optional_number(figures, "overshoot_mm"),
        _optional_number(figures, "stabilization_time_s"),
        None if barycentre is None else _position(barycentre, (2, 3)),
        tuple(p for p in points if p is not None),
        _optional_count(figures, "streamed_cycles"),
        _optional_count(figures, "unsettled_cycles"),
        _optional_number(figures, "height_error_mm"),
    )


def _decode_position(k: int, entry: object, cycles: int) -> PositionFigures:
    if not isinstance(entry, dict) or not isinstance(entry.get("name"), str):
        raise _DocumentError(f"position {k} has no name")
    commanded = _position(entry.get("commanded_base_m"), (3,))
    if commanded is None:
        raise _DocumentError(f"position {entry['name']}: commanded_base_m is not 3 numbers")
    reported = {}
    for name in REPORTED.values():
        try:
            reported[name] = _decode_figures(entry[name], cycles) if name in entry else None
        except _DocumentError as problem:
            raise _DocumentError(f"position {entry['name']}: {name} {problem}") from None
    return PositionFigures(entry["name"], commanded, reported["before"], reported["after"])


def _decode(document: object) -> VerificationDocument:
    if not isinstance(document, dict):
        raise _DocumentError("it is not a JSON object")
    if not isinstance(document.get("standard"), str):
        raise _DocumentError("no standard")
    cycles = document.get("cycles")
    if not _integer(cycles) or cycles < 2:
        raise _DocumentError("cycles is not a whole number of 2 or more")
    stream_cycles = document.get("stream_cycles")
    if not _integer(stream_cycles) or not 0 <= stream_cycles <= cycles:
        raise _DocumentError("stream_cycles is not a whole number from 0 to cycles")
    band = document.get("band_mm")
    if not _number(band) or band <= 0:
        raise _DocumentError("band_mm is not a positive number")
    time_scale = document.get("time_scale", 1.0)
    if not _number(time_scale) or time_scale <= 0:
        raise _DocumentError("time_scale is not a positive number")
    robot = document.get("robot", "")
    if not isinstance(robot, str):
        raise _DocumentError("robot is not text")
    if document.get("plane") not in ("xy", "xyz"):
        raise _DocumentError("plane is neither xy nor xyz")
    entries = document.get("positions")
    if not isinstance(entries, list) or not entries:
        raise _DocumentError("no positions")
    positions = tuple(_decode_position(k, entry, cycles) for k, entry in enumerate(entries, start=1))
    names = [p.name for p in positions]
    approaches = document.get("approaches")
    if not isinstance(approaches, list):
        raise _DocumentError("no approaches")
    records = []
    for k, a in enumerate(approaches, start=1):
        if not (isinstance(a, dict) and a.get("pass") in PASSES and a.get("position") in names
                and _integer(a.get("cycle")) and 0 <= a["cycle"] <= cycles
                and _integer(a.get("command_stamp_ns")) and _integer(a.get("reading_stamp_ns"))):  # fmt: skip
            raise _DocumentError(
                f"approach {k} is not a pass, a position, a cycle from 0 to cycles and two stamps in ns"
            )
        records.append(ApproachRecord(a["pass"], a["position"], a["cycle"], a["command_stamp_ns"],
                                      a["reading_stamp_ns"]))  # fmt: skip
    return VerificationDocument(
        document["standard"], cycles, stream_cycles, float(band), document["plane"], positions, tuple(records),
        robot, float(time_scale),
    )  # fmt: skip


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
