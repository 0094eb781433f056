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


_SHARES = (1.0, 1.0, 1.0)
"""The variance of a held joint's error over a sweep, in draws of the robot's repeatability: its mean; and its
change, the difference of two draws, whose shape is not known, half as a drift through the sweep, half as a
step at the reversal."""


def first_row(rows: np.ndarray | slice) -> int:
    """The first of a group's rows (held_joint_groups)."""
    return int(rows.start) if isinstance(rows, slice) else int(rows[0])


class SharedErrors:
    """What the held joints' rest errors shared by each continuous sweep's readings add to the free parameters'
    covariance: each shifts the solution by (J'J)^-1 J' c, c its effect on the residuals (weighted as they are).

    A held joint's error over a sweep is taken as its mean, one draw of the robot's repeatability, and its
    change from the error it came to rest with to the one it goes to (as the swept joint's reaction and a
    controller's integral action move it), the difference of two draws: half of it as a drift from the sweep's
    start to its end, linear in its readings' order (out then back: time order), half as a step at the
    reversal, where the swept joint's reaction reverses. What out and back see apart is what the swept joint's
    lost motion and the clock offset take. Counted as a drift alone, on the simulated arm (whose held joints go
    from one rest error to the other as a smoothstep over the sweep; offline, a geometric arm, the two-speed
    plan, `--joint-errors 1`, seeds 1-8) the lost motion came out at up to 3 of its stds, RMS of error/std 1.60
    (every parameter's 1.04); counted so, 0.95 (0.88). The sums J' c come chunk by chunk (`add`), with the
    Jacobian's."""

    def __init__(self, points: PointSet, groups: list[tuple[np.ndarray | slice, list[int]]], free: int) -> None:
        self.free, self.n_joints, self.groups = free, points.n_joints, groups
        self._group, self._profile = np.full(len(points), -1), np.zeros((len(points), len(_SHARES)))
        assert points.dq is not None  # groups are continuous sweeps'
        for g, (rows, _) in enumerate(groups):
            self._group[rows] = g
            if not np.any(points.dq[rows] != 0):
                self._profile[rows] = (1.0, 0.0, 0.0)  # a stop: its own rest errors, no change while it is read
                continue
            swept = int(points.sweep[first_row(rows)]) - 1
            direction = np.sign(points.dq[rows, swept])
            count = len(direction)
            self._profile[rows] = np.column_stack([np.ones(count), np.linspace(-0.5, 0.5, count),
                                                   np.where(direction == direction[0], -0.5, 0.5)])  # fmt: skip
        stds = np.asarray(ReadingNoise().joint_stds(points.joint_types))
        self._variances = np.ones((len(groups), 1, 1)) * np.array(_SHARES)[:, None] * stds**2
        for g, (_, joints) in enumerate(groups):  # only the held joints' errors
            self._variances[g, :, [k for k in range(points.n_joints) if k not in joints]] = 0.0

    @classmethod
    def of(cls, points: PointSet, free: int) -> SharedErrors | None:
        """The points' (None: no continuous sweep holds a joint still); with each stop's beside them, every joint's
        rest error there (the residuals' variance is the readings' of the sweeps, which no stop's rest error is
        in: on the simulated arm, the take-up travels a reversal test told came out at 1.6 of their stds, RMS)."""
        groups = held_joint_groups(points)
        if groups:
            assert points.dq is not None  # groups are continuous sweeps'
            groups += [(np.array([row]), list(range(points.n_joints)))
                       for row in np.flatnonzero(~np.any(points.dq != 0, axis=1))]  # fmt: skip
        return cls(points, groups, free) if groups else None

    def zeros(self) -> np.ndarray:
        """(sweeps, components, free, n) sums J' c, each joint's mean, drift and step, none added yet."""
        return np.zeros((len(self.groups), len(_SHARES), self.free, self.n_joints))

    def add(self, effects: np.ndarray, rows: slice, J: np.ndarray, columns: np.ndarray) -> None:
        """Into `effects`, the sums of the points `rows`: J (3m, free) and their joint columns (m, 3, n), weighted
        as the residuals are. Each row's effects go at its group's place, as its mean, drift and step: group by
        group (a stop is a group of one row: a design of every group at once grew with their count)."""
        label = self._group[rows]
        present = np.unique(label[label >= 0])
        components = len(_SHARES)
        profile = self._profile[rows]
        J3 = J.reshape(len(label), 3, self.free)
        for g in present:
            found = np.flatnonzero(label == g)
            # A group's rows follow each other in a chunk: a slice, no copy of J's.
            at = slice(int(found[0]), int(found[-1]) + 1) if found[-1] - found[0] + 1 == len(found) else found
            design = columns[at][:, :, None, :] * profile[at][:, None, :, None]
            product = J3[at].reshape(-1, self.free).T @ design.reshape(3 * len(found), -1)
            effects[g] += product.reshape(self.free, components, self.n_joints).transpose(1, 0, 2)

    def covariance(self, effects: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """(free, free) from the sums over all points and their J'J."""
        shifts = np.linalg.solve(normal, effects.transpose(2, 0, 1, 3).reshape(self.free, -1))
        return np.asarray((shifts * self._variances.ravel()) @ shifts.T)
