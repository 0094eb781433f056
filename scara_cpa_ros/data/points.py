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

    def __post_init__(self) -> None:
        n = len(self.sweep)
        if self.q.shape != (n, len(self.joint_types)) or self.p_tracker.shape != (n, 3) or len(self.rows) != n:
            raise PointsFileError("points, joint values and sweep labels differ in number: each point needs all three")

    @classmethod
    def from_arrays(
        cls,
        sweep: np.ndarray,
        q: np.ndarray,
        p_tracker: np.ndarray,
        joint_types: tuple[str, ...],
        rows: np.ndarray | None = None,
    ) -> PointSet:
        sweep = np.asarray(sweep, dtype=int)
        rows = np.arange(1, len(sweep) + 1) if rows is None else np.asarray(rows, dtype=int)
        return cls(sweep, np.asarray(q, dtype=float), np.asarray(p_tracker, dtype=float), tuple(joint_types), rows)

    def __len__(self) -> int:
        return len(self.sweep)

    @property
    def n_joints(self) -> int:
        return len(self.joint_types)

    def select(self, mask: np.ndarray) -> PointSet:
        """The points where mask is true."""
        return PointSet(self.sweep[mask], self.q[mask], self.p_tracker[mask], self.joint_types, self.rows[mask])

    def of_sweep(self, joint: int) -> PointSet:
        return self.select(self.sweep == joint)


def merge_repeats(points: PointSet) -> tuple[PointSet, list[str]]:
    """Exact repeats of a point (same sweep, joint values and reading: a copied line, which would
    shrink the reported std) kept once; one note per repeat, naming both rows."""
    keys = np.column_stack([points.sweep, points.q, points.p_tracker])
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    original = first[np.ravel(inverse)]
    repeats = np.flatnonzero(original != np.arange(len(points)))
    notes = [f"line {points.rows[i]} repeats line {points.rows[original[i]]} exactly: kept once" for i in repeats]
    return points.select(original == np.arange(len(points))), notes
