"""Tracker points tied to the pose they were measured at: the input of every identification."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.errors import PointsFileError


@dataclass(frozen=True)
class PointSet:
    """N tracker readings, each with the sweep it belongs to and the robot's joint values (SI)."""

    sweep: np.ndarray
    """(N,) int: the number (1-based) of the joint that the sweep moves."""
    q: np.ndarray
    """(N, n_joints): joint values, rad for revolute joints, m for prismatic ones."""
    p_tracker: np.ndarray
    """(N, 3): the target measured in the tracker frame, m."""
    joint_types: tuple[str, ...]
    rows: np.ndarray
    """(N,) int: where each point came from (a CSV line number, a message index), for messages."""
    dq: np.ndarray | None = None
    """(N, n_joints): the joint speeds at each reading's stamp (rad/s, m/s), for points measured while the
    robot moved (continuous acquisition); None for a stopped robot's."""
    covariance: np.ndarray | None = None
    """(N, 3, 3): each reading's covariance as its tracker states it, tracker frame, m^2; None unless every
    point has one (the vector adjustment then weights each reading by it)."""
    approach: np.ndarray | None = None
    """(N, n_joints): each stop's direction of approach as the sequencer recorded it, per joint +1 (from below),
    -1 (from above) or 0 (not known); None: none recorded (a points CSV, an earlier bag)."""
    travel: np.ndarray | None = None
    """(N, n_joints): each stop's travel since the joint's last reversal as the sequencer recorded it (rad, m;
    NaN not known: its lost motion taken up on its side); None: none recorded."""

    def __post_init__(self) -> None:
        n = len(self.sweep)
        if self.q.shape != (n, len(self.joint_types)) or self.p_tracker.shape != (n, 3) or len(self.rows) != n:
            raise PointsFileError("points, joint values and sweep labels differ in number: each point needs all three")
        if self.dq is not None and self.dq.shape != self.q.shape:
            raise PointsFileError("joint speeds and joint values differ in number: give a speed for every joint value")
        if self.covariance is not None and self.covariance.shape != (n, 3, 3):
            raise PointsFileError("readings and their covariances differ in number: give a 3 x 3 one for every point")
        if self.approach is not None and self.approach.shape != self.q.shape:
            raise PointsFileError("directions of approach and joint values differ in number: give one for every joint")
        if self.travel is not None and self.travel.shape != self.q.shape:
            raise PointsFileError("travels since reversal and joint values differ in number: give one for every joint")

    @classmethod
    def from_arrays(
        cls,
        sweep: np.ndarray,
        q: np.ndarray,
        p_tracker: np.ndarray,
        joint_types: tuple[str, ...],
        rows: np.ndarray | None = None,
        dq: np.ndarray | None = None,
        covariance: np.ndarray | None = None,
        approach: np.ndarray | None = None,
        travel: np.ndarray | None = None,
    ) -> PointSet:
        sweep = np.asarray(sweep, dtype=int)
        rows = np.arange(1, len(sweep) + 1) if rows is None else np.asarray(rows, dtype=int)
        speeds = None if dq is None else np.asarray(dq, dtype=float)
        stated = None if covariance is None else np.asarray(covariance, dtype=float)
        sides = None if approach is None else np.asarray(approach, dtype=float)
        travels = None if travel is None else np.asarray(travel, dtype=float)
        return cls(sweep, np.asarray(q, dtype=float), np.asarray(p_tracker, dtype=float), tuple(joint_types), rows,
                   speeds, stated, sides, travels)  # fmt: skip

    def __len__(self) -> int:
        return len(self.sweep)

    @property
    def n_joints(self) -> int:
        return len(self.joint_types)

    @property
    def directions(self) -> np.ndarray | None:
        """(N, n) each joint's direction of travel to its value (+1, -1; 0 not known): a continuous reading's from
        its speeds (travel_directions), a stop's its recorded approach; None: none known."""
        if self.dq is None:
            return self.approach
        moving = travel_directions(self.dq)
        if self.approach is None:
            return moving
        return np.where(np.any(self.dq != 0, axis=1, keepdims=True), moving, self.approach)

    @property
    def continuous(self) -> bool:
        """Whether the points were measured while the robot moved (they carry joint speeds)."""
        return self.dq is not None

    def select(self, mask: np.ndarray | slice) -> PointSet:
        """The points where mask is true (or in the slice: views of these points' arrays)."""
        dq = None if self.dq is None else self.dq[mask]
        covariance = None if self.covariance is None else self.covariance[mask]
        approach = None if self.approach is None else self.approach[mask]
        travel = None if self.travel is None else self.travel[mask]
        return PointSet(self.sweep[mask], self.q[mask], self.p_tracker[mask], self.joint_types, self.rows[mask], dq,
                        covariance, approach, travel)  # fmt: skip

    def joined(self, other: PointSet) -> PointSet:
        """These points, then `other`'s (of the same joints), rows numbered anew; a stopped robot's speeds
        are 0 beside a continuous campaign's; covariances only if both sets have them."""
        speeds = None
        if self.dq is not None or other.dq is not None:
            speeds = np.vstack([np.zeros_like(p.q) if p.dq is None else p.dq for p in (self, other)])
        both = self.covariance is not None and other.covariance is not None
        covariance = np.concatenate([self.covariance, other.covariance]) if both else None
        approach = None
        if self.approach is not None or other.approach is not None:
            approach = np.vstack([np.zeros_like(p.q) if p.approach is None else p.approach for p in (self, other)])
        travel = None
        if self.travel is not None or other.travel is not None:
            travel = np.vstack([np.full_like(p.q, np.nan) if p.travel is None else p.travel for p in (self, other)])
        return PointSet.from_arrays(
            np.concatenate([self.sweep, other.sweep]), np.vstack([self.q, other.q]),
            np.vstack([self.p_tracker, other.p_tracker]), self.joint_types, dq=speeds, covariance=covariance,
            approach=approach, travel=travel,
        )  # fmt: skip

    def at_time_offset(self, time_offset_s: float) -> PointSet:
        """The points with the joint values of the instant each reading was taken, for a tracker clock that
        runs `time_offset_s` ahead of the robot's: q(t - offset), to first order q - dq offset."""
        if self.dq is None or time_offset_s == 0.0:
            return self
        q = self.q - self.dq * time_offset_s
        return PointSet(self.sweep, q, self.p_tracker, self.joint_types, self.rows, self.dq, self.covariance,
                        self.approach, self.travel)  # fmt: skip

    def of_sweep(self, joint: int) -> PointSet:
        return self.select(self.sweep == joint)


def travel_directions(dq: np.ndarray) -> np.ndarray:
    """(N, n) each joint's direction of travel to its value, from the points' joint speeds: a moving joint's,
    and +1 for a joint a continuous sweep holds still (sequencing.continuous.approach_pose brings it from
    below); 0 at a stop (unknown)."""
    moving = np.any(dq != 0, axis=1, keepdims=True)
    return np.where(dq != 0, np.sign(dq), np.where(moving, 1.0, 0.0))


def merge_repeats(points: PointSet) -> tuple[PointSet, list[str]]:
    """Exact repeats of a point (same sweep, joint values and reading: a copied line, which would
    shrink the reported std) kept once; one note per repeat, naming both rows."""
    keys = np.column_stack([points.sweep, points.q, points.p_tracker, *([] if points.dq is None else [points.dq])])
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    original = first[np.ravel(inverse)]
    repeats = np.flatnonzero(original != np.arange(len(points)))
    notes = [f"line {points.rows[i]} repeats line {points.rows[original[i]]} exactly: kept once" for i in repeats]
    return points.select(original == np.arange(len(points))), notes
