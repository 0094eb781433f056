"""A continuous campaign's stream, joint states and sweep events, collected in any order (live and from a bag
alike), each reading given its sweep by its stamp and each sweep paired (sweep_pairing)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.data.tied_points import TiedPoints
from scara_cpa_ros.frames import TRACKER_FRAME
from scara_cpa_ros.identification.sweep_pairing import PairedSweep, missing_readings, pair
from scara_cpa_ros.model.vector_model import REVOLUTE
from scara_cpa_ros.robot.description import in_joint_order
from scara_cpa_ros.sequencing.continuous import GAP_S, LEAD_S, Event, SweepEvent
from scara_cpa_ros.sequencing.plan import ContinuousSweep, Plan
from scara_cpa_ros.stamps import NS_PER_S


class _Growing:
    """Rows appended one batch at a time, read as one array (a stream must not cost a Python object a value)."""

    def __init__(self, width: int) -> None:
        self._chunks: list[np.ndarray] = []
        self._width = width

    def add(self, rows: np.ndarray) -> None:
        self._chunks.append(np.asarray(rows, dtype=float).reshape(-1, self._width))

    def deduplicate(self) -> None:
        """Keeps the first row of each value of the first column (a stamp), in the order of that column."""
        rows = self.array()
        _, first = np.unique(rows[:, 0], return_index=True)
        self._chunks = [rows[first]]

    def array(self) -> np.ndarray:
        if len(self._chunks) > 1:
            self._chunks = [np.vstack(self._chunks)]
        return self._chunks[0] if self._chunks else np.zeros((0, self._width))


class SweepStream:
    """Collects, in any order, the joint states (in the plan's joint order), the stream's batches and the
    sweeps' events; `paired()` ties the readings of each sweep swept to its end, by their stamps alone."""

    def __init__(
        self, plan: Plan, joint_names: Sequence[str], campaign_id: str | None = None, frame_id: str = TRACKER_FRAME
    ) -> None:
        self.plan = plan
        self.joint_names = tuple(joint_names)
        self.campaign_id = campaign_id
        self.frame_id = frame_id
        self._states = _Growing(1 + len(plan.joint_types))
        self._readings = _Growing(4)
        """stamp (ns, as float of the stamp less the first one), x, y, z."""
        self._origin_ns: int | None = None
        self._events: set[SweepEvent] = set()
        self.readings = 0

    def _relative(self, ns: np.ndarray | int) -> np.ndarray:
        """ns since the first stamp seen, as float64 (exact to the ns for a campaign of months)."""
        if self._origin_ns is None:
            self._origin_ns = int(np.min(ns))
        return (np.asarray(ns, dtype=np.int64) - self._origin_ns).astype(float)

    def joint_state(self, names: Sequence[str], stamp_ns: int, position: Sequence[float] | np.ndarray) -> None:
        """A sensor_msgs/JointState's names, stamp and positions (matched by name; one without all of the
        plan's joints, or not finite, is not kept)."""
        ordered = in_joint_order(self.joint_names, names, position, ())
        if ordered is not None and np.all(np.isfinite(ordered[0])):
            self._states.add(np.concatenate([self._relative(stamp_ns).reshape(1), ordered[0]]))

    def batch(self, stamps_ns: np.ndarray, p_tracker: np.ndarray, frame_id: str) -> str | None:
        """Keeps a batch of the stream; returns why it was set aside, if it was."""
        if frame_id != self.frame_id:
            return f"a stream batch in frame {frame_id!r}, not {self.frame_id!r}: set aside"
        if not np.all(np.isfinite(p_tracker)):
            return f"a stream batch of {len(p_tracker)} readings has non-finite coordinates: set aside"
        if not len(stamps_ns):
            return None  # an empty batch: nothing to keep
        stamps = self._relative(stamps_ns)
        self._readings.add(np.column_stack([stamps, p_tracker]))
        self.readings += len(stamps)
        return None

    def merge(self, other: SweepStream) -> int:
        """Everything `other` collected (a restarted node's, from the campaign's bag so far) kept here too; a
        reading both hold, or this one received twice, is kept once. Returns how many readings were new."""
        if other._origin_ns is None:
            self._events |= other._events
            return 0
        self._readings.deduplicate()
        before = len(self._readings.array())
        shift = float(other._origin_ns - (self._origin_ns if self._origin_ns is not None else other._origin_ns))
        self._origin_ns = other._origin_ns if self._origin_ns is None else self._origin_ns
        for mine, theirs in ((self._states, other._states), (self._readings, other._readings)):
            rows = theirs.array().copy()
            rows[:, 0] += shift
            mine.add(rows)
            mine.deduplicate()
        self._events |= other._events
        self.readings = len(self._readings.array())
        return self.readings - before

    def holds_ends_of(self, other: SweepStream) -> bool:
        """Whether this stream (a bag's so far) holds every sweep end `other` holds, and a joint state stamped
        after the last of them: the recorder has written each sweep's joint states to its end."""
        ends = [e.stamp_ns for e in other._events if e.event == Event.END]
        if not ends:
            return True
        states = self._states.array()
        if not other._events <= self._events or self._origin_ns is None or not len(states):
            return False
        return self._origin_ns + float(states[:, 0].max()) > max(ends)

    def event(self, event: SweepEvent) -> str | None:
        """Keeps a sweep's start or end; returns why it was set aside, if it was."""
        if self.campaign_id is not None and event.campaign_id != self.campaign_id:
            return f"a sweep event of campaign {event.campaign_id}, not {self.campaign_id}: set aside"
        if not 1 <= event.sweep <= len(self.plan.continuous) or event.joint != self._sweep(event.sweep).joint:
            return f"a sweep event names sweep {event.sweep} of joint {event.joint}, not one of the plan's: set aside"
        self._events.add(event)
        return None

    def _sweep(self, number: int) -> ContinuousSweep:
        return self.plan.continuous[number - 1]

    def _intervals(self) -> dict[int, tuple[int, int]]:
        """Each sweep's last complete run: its start and end stamps (robot clock, ns)."""
        runs: dict[int, tuple[int, int]] = {}
        starts: dict[int, int] = {}
        for event in sorted(self._events, key=lambda e: (e.stamp_ns, e.event == Event.START)):
            if event.event == Event.START:
                starts[event.sweep] = event.stamp_ns
            elif event.complete and event.sweep in starts:
                runs[event.sweep] = (starts.pop(event.sweep), event.stamp_ns)
        return runs

    @property
    def complete(self) -> bool:
        """Whether every continuous sweep of the plan was swept to its end."""
        return len(self._intervals()) == len(self.plan.continuous)

    def _runs(self) -> list[tuple[float, float]]:
        """Every run of every sweep, complete or cut short: its start and its end (relative ns, robot clock; an
        end not in yet: +inf), in the order of the starts."""
        origin = self._origin_ns or 0
        events = sorted(self._events, key=lambda e: (e.stamp_ns, e.event == Event.START))
        runs = []
        for i, event in enumerate(events):
            if event.event == Event.START:
                end = next((e.stamp_ns for e in events[i + 1 :] if e.sweep == event.sweep), None)
                runs.append((float(event.stamp_ns - origin), math.inf if end is None else float(end - origin)))
        return runs

    def _owners(self, stamps: np.ndarray) -> np.ndarray:
        """(m,) the start (relative ns) of the run each reading belongs to, by its stamp (nan: none).

        The stream is off between runs, so its readings come in stretches apart by a gap in their stamps; each
        stretch belongs to the run its stamps fall in, on the tracker's clock: each run streams from LEAD_S
        before its start to its end, offset by the tracker's clock, which is found as the offset that puts the
        most of the stretches inside the runs; a stretch over several runs is shared among them at their
        windows' edges. When and in which order readings and events arrive does not count (a loaded node, a
        replay at another rate, the receiver's clock)."""
        owner = np.full(len(stamps), np.nan)
        runs = self._runs()
        if not len(stamps) or not runs:
            return owner
        cut = np.flatnonzero(np.diff(stamps) >= GAP_S * NS_PER_S) + 1
        first, last = np.r_[0, cut], np.r_[cut, len(stamps)] - 1
        opened = np.array([start - LEAD_S * NS_PER_S for start, _ in runs])
        closed = np.array([end for _, end in runs])
        closed = np.where(np.isfinite(closed), closed, np.r_[opened[1:], math.inf])
        # The offset puts some run's edge on some stretch's edge; the longest stretches are the sweeps (the
        # others: a stream left on, a beam break's pieces), so they alone are tried, however many others there are.
        longest = np.argsort(stamps[first] - stamps[last])[: 2 * len(runs)]
        candidates = np.unique(np.concatenate([np.subtract.outer(stamps[first[longest]], opened).ravel(),
                                               np.subtract.outer(stamps[last[longest]], closed).ravel()]))  # fmt: skip
        candidates = candidates[np.isfinite(candidates)]

        def overlap(offset: float) -> np.ndarray:
            """(stretches, runs) how much of each stretch each run holds, the tracker's clock `offset` ahead (ns,
            and 1 for the instant of a stretch of one reading)."""
            low = np.maximum(stamps[first][:, None], opened[None, :] + offset)
            high = np.minimum(stamps[last][:, None], closed[None, :] + offset)
            return np.where(high >= low, high - low + 1.0, 0.0)

        offset = max(candidates, key=lambda c: float(overlap(c).max(axis=1).sum()))
        best = overlap(offset)
        for i, row in enumerate(best):
            held = np.flatnonzero(row > 0)
            if len(held) == 1:
                owner[first[i] : last[i] + 1] = runs[held[0]][0]
            elif len(held) > 1:
                # A stretch over several runs (the stream left on across a restart of the sequencer): each
                # reading to the latest run whose window holds it, or to the nearest of them.
                part = slice(first[i], last[i] + 1)
                start, end = opened[held] + offset, closed[held] + offset
                at = stamps[part][:, None]
                distance = np.maximum(start[None, :] - at, 0.0) + np.maximum(at - end[None, :], 0.0)
                latest = np.where(distance == 0.0, start[None, :], -np.inf)
                choice = np.where(np.isfinite(latest.max(axis=1)), latest.argmax(axis=1), distance.argmin(axis=1))
                owner[part] = np.array([runs[j][0] for j in held])[choice]
        return owner

    def paired(self) -> tuple[list[PairedSweep], list[str]]:
        """The paired sweeps, and why each other sweep of the plan is not."""
        intervals = self._intervals()
        readings = self._readings.array()
        readings = readings[np.argsort(readings[:, 0], kind="stable")]
        owner = self._owners(readings[:, 0])
        states = self._states.array()
        states = states[np.argsort(states[:, 0], kind="stable")]
        origin = self._origin_ns or 0
        paired, problems = [], []
        for number, sweep in enumerate(self.plan.continuous, start=1):
            name = f"continuous sweep {number} (joint {sweep.joint})"
            if number not in intervals:
                problems.append(f"{name}: never swept to its end (paused, aborted, or not recorded): not used")
                continue
            start, end = (float(s - origin) for s in intervals[number])
            first = start - LEAD_S * NS_PER_S
            during = states[(states[:, 0] >= first) & (states[:, 0] <= end)]
            revolute = self.plan.joint_types[sweep.joint - 1] == REVOLUTE
            owned = readings[owner == start]
            missing, longest_s = missing_readings(owned[:, 0])
            if missing:
                problems.append(
                    f"{name}: {missing} of its stream's {len(owned) + missing} readings did not arrive (gaps in "
                    f"their stamps, the longest {longest_s:.3f} s): paired from those that did; a replay too fast "
                    "for this machine? replay it slower, or identify the bag"
                )
            result = pair(number, sweep, during, owned, origin, revolute)
            if isinstance(result, str):
                problems.append(f"{name}: {result}: not used")
            else:
                paired.append(result)
        return paired, problems

    def point_set(self) -> tuple[PointSet | None, np.ndarray, list[str]]:
        """Every paired sweep's points (or None), their stamps (ns) and the problems of the others."""
        paired, problems = self.paired()
        if not paired:
            return None, np.zeros(0, dtype=np.int64), problems
        points = PointSet.from_arrays(
            np.concatenate([np.full(len(s.stamps_ns), s.joint) for s in paired]),
            np.vstack([s.q for s in paired]), np.vstack([s.p_tracker for s in paired]), self.plan.joint_types,
            dq=np.vstack([s.dq for s in paired]),
        )  # fmt: skip
        return points, np.concatenate([s.stamps_ns for s in paired]), problems


def campaign_points(
    tied: TiedPoints, stream: SweepStream | None, left_out: set[int] | None = None
) -> tuple[PointSet | None, list[int], list[str]]:
    """The stops' points, then the continuous sweeps' (less the stamps `left_out`); the stamp of each (row k
    is stamps[k - 1]); why a continuous sweep could not be paired. None: no point at all."""
    stamps = tied.paired_stamps
    points = tied.point_set() if stamps else None
    if stream is None:
        return points, stamps, []
    swept, swept_stamps, problems = stream.point_set()
    if swept is None:
        return points, stamps, problems
    kept = ~np.isin(swept_stamps, list(left_out or ()))
    swept = swept.select(kept)
    joined = swept if points is None else points.joined(swept)
    return joined, [*stamps, *(int(s) for s in swept_stamps[kept])], problems
