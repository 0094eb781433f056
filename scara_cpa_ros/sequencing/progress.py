"""The sequencer's progress file: the stops measured so far with their ties, and the continuous sweeps swept
whole, so that a restart resumes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from scara_cpa_ros.errors import ProgressFileError
from scara_cpa_ros.files import load_yaml, write_atomically


@dataclass(frozen=True)
class TiedStop:
    """A measured stop: its reading's stamp is the key that ties the reading to the commanded pose."""

    stop: int
    """1-based, in plan order."""
    sweep: int
    stamp_ns: int
    q: tuple[float, ...]
    """The commanded pose, SI."""
    approach: tuple[float, ...] = ()
    """Each joint's direction of approach: +1 it came to its value from below (the last move that moved it went
    up), -1 from above, 0 not known (not moved since the sequencer started, or its settling took it back:
    robot.approach); empty: none known at all."""
    travel: tuple[float, ...] = ()
    """Each joint's commanded travel since its last reversal (rad, m; NaN not known: ApproachSides.travels);
    empty: none known at all."""


@dataclass(frozen=True)
class SweptRun:
    """A continuous sweep streamed whole: its start and end events' stamps (robot clock, ns) name its run."""

    sweep: int
    """1-based, in the plan's order of continuous sweeps."""
    start_ns: int
    end_ns: int


@dataclass(frozen=True)
class SavedProgress:
    campaign_id: str
    done: tuple[TiedStop, ...]
    swept: tuple[SweptRun, ...] = ()


def _tied_stop(record: Any) -> TiedStop:
    q = record["q"]
    if not isinstance(q, list) or not all(isinstance(v, (int, float)) for v in q):
        raise TypeError("q")
    approach = record.get("approach", [])  # none in a file of an earlier version
    if not isinstance(approach, list) or not all(v in (-1, 0, 1) for v in approach) or len(approach) not in (0, len(q)):
        raise TypeError("approach")
    travel = record.get("travel", [])  # none in a file of an earlier version
    if not isinstance(travel, list) or not all(isinstance(v, (int, float)) and not v < 0 for v in travel) or len(
            travel) not in (0, len(q)):  # fmt: skip
        raise TypeError("travel")
    return TiedStop(int(record["stop"]), int(record["sweep"]), int(record["stamp_ns"]), tuple(float(v) for v in q),
                    tuple(float(v) for v in approach), tuple(travel))  # fmt: skip


def _swept_runs(records: Any) -> tuple[SweptRun, ...]:
    runs = tuple(SweptRun(int(r["sweep"]), int(r["start_ns"]), int(r["end_ns"])) for r in records)
    if [r.sweep for r in runs] != list(range(1, len(runs) + 1)):
        raise ValueError("swept")  # sweeps are swept in the plan's order, each once whole
    return runs


def _record(stop: TiedStop) -> dict[str, Any]:
    return {"stop": stop.stop, "sweep": stop.sweep, "stamp_ns": stop.stamp_ns, "q": list(stop.q),
            "approach": [int(v) for v in stop.approach], "travel": [float(v) for v in stop.travel]}  # fmt: skip


class ProgressFile:
    """YAML: `plan` (the plan file's text), `campaign_id`, `done` (one entry per tied stop, its `approach` and `travel`
    none in a file of an earlier version), `swept` (one entry per continuous sweep swept whole; none in a file of an
    earlier version)."""

    def __init__(self, path: Path, plan_text: str) -> None:
        self.path = path
        self.plan_text = plan_text

    def load(self) -> SavedProgress | None:
        """What an earlier sequencer of this plan saved; None when there is no file yet."""
        if not self.path.exists():
            return None
        try:
            document = load_yaml(self.path.read_text(encoding="utf-8"))
            same_plan = document["plan"] == self.plan_text
            progress = SavedProgress(str(document["campaign_id"]), tuple(_tied_stop(r) for r in document["done"]),
                                     _swept_runs(document.get("swept", [])))  # fmt: skip
        except (OSError, UnicodeDecodeError, yaml.YAMLError, TypeError, KeyError, ValueError):
            raise ProgressFileError(f"{self.path}: not a sequencer progress file: remove it to start over") from None
        if not same_plan:
            raise ProgressFileError(f"{self.path} is the progress of another plan: remove it to start over")
        return progress

    def save(self, campaign_id: str, done: Sequence[TiedStop], swept: Sequence[SweptRun] = ()) -> None:
        document = {
            "plan": self.plan_text,
            "campaign_id": campaign_id,
            "done": [_record(s) for s in done],
            "swept": [{"sweep": r.sweep, "start_ns": r.start_ns, "end_ns": r.end_ns} for r in swept],
        }
        try:
            write_atomically(self.path, yaml.safe_dump(document))
        except OSError as error:
            raise ProgressFileError(f"{self.path}: cannot save the progress ({error.strerror}): free space") from None
