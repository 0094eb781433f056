"""The rest errors of the joints each continuous sweep holds still: one draw for all of its readings, which no
number of readings averages out, counted in the free parameters' covariance."""

from __future__ import annotations

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.model.reading_noise import ReadingNoise


def held_joint_groups(points: PointSet) -> list[tuple[np.ndarray | slice, list[int]]]:
    """Each continuous sweep: its rows (a slice where they follow each other) and the joints it holds still
    (0-based). The readings of a sweep share those joints' rest errors (one draw of the robot's repeatability
    each), which no number of readings averages out; each sweep comes to rest afresh
    (sequencing.continuous.APPROACH_RAD), so sweeps of the same range draw their own."""
    if points.dq is None:
        return []
    moving = np.flatnonzero(np.any(points.dq != 0, axis=1))
    held = np.ones((len(moving), points.n_joints), dtype=bool)
    held[np.arange(len(moving)), points.sweep[moving] - 1] = False
    # A sweep is its swept joint and the values the others are held at, over readings that follow each other.
    keys = np.column_stack([points.sweep[moving], np.where(held, np.round(points.q[moving], 9), 0.0)])
    ends = np.flatnonzero(np.any(keys[1:] != keys[:-1], axis=1)) + 1
    groups: list[tuple[np.ndarray | slice, list[int]]] = []
    for rows in np.split(moving, ends) if len(moving) else []:
        joint = points.sweep[rows[0]] - 1
        # A sweep is out, then back (rows in time order): the next of the range starts where the direction
        # turns to the first's again.
        direction = np.sign(points.dq[rows, joint])
        starts = np.flatnonzero((direction[1:] == direction[0]) & (direction[:-1] != direction[0])) + 1
        joints = [k for k in range(points.n_joints) if k != joint]
        for swept in np.split(rows, starts):
            contiguous = swept[-1] - swept[0] + 1 == len(swept)
            groups.append((slice(int(swept[0]), int(swept[-1]) + 1) if contiguous else swept, joints))
    return groups


class SharedErrors:
    """What the held joints' rest errors shared by each continuous sweep's readings add to the free parameters'
    covariance: each shifts the solution by (J'J)^-1 J' c, c its effect on the residuals (weighted as they are).

    A held joint's error over a sweep is taken as its mean, one draw of the robot's repeatability, and a drift
    from the sweep's start to its end, linear in its readings' order (out then back: time order), the
    difference of two draws (the error it came to rest with and the one it goes to, as the swept joint's
    reaction and a controller's integral action move it). Out and back see the drift at other times: it is
    what the clock offset's std counts. The sums J' c come chunk by chunk (`add`), with the Jacobian's."""

    def __init__(self, points: PointSet, groups: list[tuple[np.ndarray | slice, list[int]]], free: int) -> None:
        self.free, self.n_joints, self.groups = free, points.n_joints, groups
        self._group, self._position = np.full(len(points), -1), np.zeros(len(points))
        for g, (rows, _) in enumerate(groups):
            self._group[rows] = g
            self._position[rows] = np.linspace(-0.5, 0.5, len(self._position[rows]))
        stds = np.asarray(ReadingNoise().joint_stds(points.joint_types))
        self._variances = np.ones((len(groups), 1, 1)) * np.array([1.0, 2.0])[:, None] * stds**2
        for g, (_, joints) in enumerate(groups):  # only the held joints' errors
            self._variances[g, :, [k for k in range(points.n_joints) if k not in joints]] = 0.0

    @classmethod
    def of(cls, points: PointSet, free: int) -> SharedErrors | None:
        """The points' (None: no continuous sweep holds a joint still)."""
        groups = held_joint_groups(points)
        return cls(points, groups, free) if groups else None

    def zeros(self) -> np.ndarray:
        """(sweeps, 2, free, n) sums J' c, each joint's mean and drift, none added yet."""
        return np.zeros((len(self.groups), 2, self.free, self.n_joints))

    def add(self, effects: np.ndarray, rows: slice, J: np.ndarray, columns: np.ndarray) -> None:
        """Into `effects`, the sums of the points `rows`: J (3m, free) and their joint columns (m, 3, n), weighted
        as the residuals are. Each row's effects go at its sweep's place, as its mean and as its drift: one
        product with J'."""
        label = self._group[rows]
        present = np.unique(label[label >= 0])
        if not len(present):
            return
        design = np.zeros((len(label), 3, len(present), 2, self.n_joints))
        for i, g in enumerate(present):
            at = label == g
            design[at, :, i, 0] = columns[at]
            design[at, :, i, 1] = columns[at] * self._position[rows][at, None, None]
        product = J.T @ design.reshape(3 * len(label), -1)
        effects[present] += product.reshape(self.free, len(present), 2, self.n_joints).transpose(1, 2, 0, 3)

    def covariance(self, effects: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """(free, free) from the sums over all points and their J'J."""
        shifts = np.linalg.solve(normal, effects.transpose(2, 0, 1, 3).reshape(self.free, -1))
        return np.asarray((shifts * self._variances.ravel()) @ shifts.T)
