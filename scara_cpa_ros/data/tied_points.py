"""Tracker readings paired, by stamp, with the poses the sequencer tied them to; bad ones set aside."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.frames import TRACKER_FRAME

# A reading no pose claims within this time of its arrival never will (a tracker streaming continuously):
# dropped. Counted in arrival time: a replay many times faster than the campaign brings its poses as late.
UNCLAIMED_HORIZON_NS = 30_000_000_000


class TiedPoints:
    """Collects readings and poses in any order; `point_set()` gives the pairs, in stamp order.

    Readings that no pose claims within UNCLAIMED_HORIZON_NS of the newest's arrival are forgotten, so that
    memory stays flat under a streaming tracker.
    """

    def __init__(self, joint_types: tuple[str, ...], frame_id: str = TRACKER_FRAME) -> None:
        self.joint_types = joint_types
        self.frame_id = frame_id
        self._readings: dict[int, tuple[float, float, float]] = {}
        self._poses: dict[int, tuple[int, np.ndarray, np.ndarray, np.ndarray]] = {}
        """Stamp -> the sweep, the joint values, each joint's direction of approach and its travel since its last
        reversal (NaN not known) of a tied pose."""
        self._covariances: dict[int, np.ndarray] = {}
        """Stamp -> the covariance the tracker states for that reading (3, 3), m^2."""
        self._quarantined: dict[int, str] = {}
        self._latest_reading_ns = 0
        self._arrivals: deque[tuple[int, int]] = deque()
        """(arrival, stamp) of each reading kept, in the order they came."""
        self.forgotten = 0
        self.set_aside: list[str] = []

    def _reject(self, reason: str) -> str:
        self.set_aside.append(reason)
        return reason

    def add_reading(
        self, stamp_ns: int, frame_id: str, p_tracker: Sequence[float] | np.ndarray, arrival_ns: int | None = None
    ) -> str | None:
        """Keeps a reading, arrived at arrival_ns (a live node's clock; None: its stamp, as for a bag read in
        stamp order); returns why it was set aside, if it was (kept cheap: a tracker may stream)."""
        x, y, z = p_tracker
        p = (float(x), float(y), float(z))
        if frame_id != self.frame_id:
            return self._reject(f"reading at {stamp_ns} ns is in frame {frame_id!r}, not {self.frame_id!r}: set aside")
        if not (math.isfinite(p[0]) and math.isfinite(p[1]) and math.isfinite(p[2])):
            return self._reject(f"reading at {stamp_ns} ns has non-finite coordinates: set aside")
        if stamp_ns in self._readings:
            if self._readings[stamp_ns] == p:
                return None  # the same reading again (a replayed history, a recovery): nothing new
            return self._reject(f"a second reading stamped {stamp_ns} ns: the first is kept")
        self._readings[stamp_ns] = p
        arrival = stamp_ns if arrival_ns is None else arrival_ns
        self._arrivals.append((arrival, stamp_ns))
        self._forget_unclaimed(arrival)
        if stamp_ns < self._latest_reading_ns:
            return f"reading at {stamp_ns} ns arrived after a later one: kept (points are paired by stamp)"
        self._latest_reading_ns = stamp_ns
        return None

    def has_reading(self, stamp_ns: int) -> bool:
        return stamp_ns in self._readings

    def is_paired(self, stamp_ns: int) -> bool:
        return stamp_ns in self._readings and stamp_ns in self._poses

    def _forget_unclaimed(self, newest_ns: int) -> None:
        while self._arrivals and newest_ns - self._arrivals[0][0] > UNCLAIMED_HORIZON_NS:
            _, stamp = self._arrivals.popleft()
            if stamp not in self._poses and self._readings.pop(stamp, None) is not None:
                self._covariances.pop(stamp, None)
                self.forgotten += 1

    def add_pose(
        self,
        stamp_ns: int,
        sweep: int,
        pose: Sequence[float] | np.ndarray,
        approach: Sequence[float] | np.ndarray = (),
        travel: Sequence[float] | np.ndarray = (),
    ) -> str | None:
        """Keeps a pose (joint values, SI) tied to the reading of the same stamp, with each joint's direction of
        approach (+1, -1, 0: the tied JointState's velocity; any other `approach`, none or an earlier
        sequencer's speeds at the measurement, is not known: 0) and its travel since its last reversal (rad, m:
        the tied JointState's effort; NaN not known, and so is all of it unless each is NaN or 0 or more)."""
        q = np.asarray(pose, dtype=float)
        sides = np.asarray(approach, dtype=float)
        if sides.shape != q.shape or not np.all(np.isin(sides, (-1.0, 0.0, 1.0))):
            sides = np.zeros_like(q)
        travels = np.asarray(travel, dtype=float)
        if travels.shape != q.shape or np.any(travels < 0) or np.any(np.isinf(travels)):
            travels = np.full_like(q, np.nan)
        if len(q) != len(self.joint_types):
            return self._reject(
                f"pose at {stamp_ns} ns has {len(q)} joint values, the robot {len(self.joint_types)}: set aside"
            )
        if not np.all(np.isfinite(q)):
            return self._reject(f"pose at {stamp_ns} ns has non-finite joint values: set aside")
        if not 1 <= sweep <= len(self.joint_types):
            return self._reject(f"pose at {stamp_ns} ns names sweep {sweep}, not a joint of the robot: set aside")
        if stamp_ns in self._poses:
            if self._poses[stamp_ns][0] == sweep and np.array_equal(self._poses[stamp_ns][1], q):
                return None
            return self._reject(f"a second pose stamped {stamp_ns} ns: the first is kept")
        self._poses[stamp_ns] = (sweep, q, sides, travels)
        return None

    def add_covariance(self, stamp_ns: int, covariance: np.ndarray) -> str | None:
        """Keeps the covariance the tracker states for the reading of this stamp (3, 3), m^2; returns why it
        was set aside, if it was (a point without one makes the fit unweighted)."""
        c = np.asarray(covariance, dtype=float)
        scale = float(np.max(np.abs(c))) if c.size and np.all(np.isfinite(c)) else 0.0
        if c.shape != (3, 3) or not scale or np.max(np.abs(c - c.T)) > 1e-9 * scale:
            return self._reject(f"the covariance stated for the reading at {stamp_ns} ns is not a symmetric 3 x 3 "
                                "matrix: set aside")  # fmt: skip
        c = (c + c.T) / 2
        if np.linalg.eigvalsh(c)[0] <= 0:
            return self._reject(f"the covariance stated for the reading at {stamp_ns} ns is not positive definite: "
                                "set aside")  # fmt: skip
        if stamp_ns in self._covariances and not np.array_equal(self._covariances[stamp_ns], c):
            return self._reject(f"a second covariance for the reading at {stamp_ns} ns: the first is kept")
        self._covariances[stamp_ns] = c
        return None

    @property
    def covariances_missing(self) -> int:
        """Paired points without a stated covariance, when some have one (0 when none has)."""
        stamps = self.paired_stamps
        have = sum(1 for s in stamps if s in self._covariances)
        return len(stamps) - have if have else 0

    def merge(self, other: TiedPoints) -> None:
        """Adds another collection's readings, poses and covariances (e.g. recovered from a bag)."""
        # Poses first: a reading whose pose is already here is never forgotten as unclaimed.
        for stamp, (sweep, q, approach, travel) in other._poses.items():
            self.add_pose(stamp, sweep, q, approach, travel)
        for stamp, p in other._readings.items():
            self.add_reading(stamp, self.frame_id, p)
        for stamp, c in other._covariances.items():
            self.add_covariance(stamp, c)

    @property
    def paired_stamps(self) -> list[int]:
        # From the poses' side: a streaming tracker holds far more readings than there are poses.
        return sorted(s for s in self._poses if s in self._readings and s not in self._quarantined)

    @property
    def readings_without_pose(self) -> list[int]:
        return sorted(set(self._readings) - set(self._poses))

    @property
    def quarantined(self) -> dict[int, str]:
        """Stamp -> why the pair was set aside."""
        return dict(self._quarantined)

    def quarantine_stamps(self, stamps: Sequence[int], reason: str) -> None:
        """Sets aside the pairs of these stamps."""
        for stamp in stamps:
            self._quarantined[stamp] = reason

    def __len__(self) -> int:
        return len(self.paired_stamps)

    def point_set(self) -> PointSet:
        """The paired points; rows number them 1, 2, ... in stamp order (the order of the stops); with their
        stated covariances when every one has one."""
        stamps = self.paired_stamps
        n = len(self.joint_types)
        stated = bool(stamps) and all(s in self._covariances for s in stamps)
        approach = np.array([self._poses[s][2] for s in stamps]).reshape(len(stamps), n)
        travel = np.array([self._poses[s][3] for s in stamps]).reshape(len(stamps), n)
        return PointSet.from_arrays(
            np.array([self._poses[s][0] for s in stamps], dtype=int),
            np.array([self._poses[s][1] for s in stamps]).reshape(len(stamps), n),
            np.array([self._readings[s] for s in stamps]).reshape(len(stamps), 3),
            self.joint_types,
            covariance=np.array([self._covariances[s] for s in stamps]) if stated else None,
            approach=approach if approach.any() else None,
            travel=travel if np.isfinite(travel).any() else None,
        )
