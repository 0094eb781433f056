"""Campaign plans: the stopped poses of each single-joint sweep, in order, repeats included."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Plan:
    """Poses to stop at and measure: sweep labels (the joint that moves) and joint values, SI.

    A pose listed twice in a row is measured twice, the target being re-seated between the two
    (as in the paper's Appendix A).
    """

    joint_types: tuple[str, ...]
    sweep: np.ndarray
    """(N,) int."""
    q: np.ndarray
    """(N, n_joints): rad for revolute joints, m for prismatic ones."""

    def __len__(self) -> int:
        return len(self.sweep)

    @property
    def repeated(self) -> np.ndarray:
        """(N,) whether a pose repeats the one before it (its target was re-seated)."""
        same = np.all(self.q[1:] == self.q[:-1], axis=1) & (self.sweep[1:] == self.sweep[:-1])
        return np.concatenate([[False], same])


def sweep_plan(
    joint_types: tuple[str, ...],
    home: np.ndarray,
    sweeps: dict[int, np.ndarray],
    repeats: dict[int, np.ndarray] | None = None,
) -> Plan:
    """A plan that moves each joint k alone through sweeps[k] (SI), the others at home.

    repeats[k] lists the values of joint k measured a second time.
    """
    labels, poses = [], []
    repeats = repeats or {}
    for joint, values in sorted(sweeps.items()):
        values = np.asarray(values, dtype=float)
        repeated = np.asarray(repeats.get(joint, []), dtype=float)
        counts = 1 + (np.abs(values[:, None] - repeated[None, :]) <= 1e-12).any(axis=1)
        pose = np.tile(np.asarray(home, dtype=float), (len(values), 1))
        pose[:, joint - 1] = values
        labels.append(np.full(int(counts.sum()), joint))
        poses.append(np.repeat(pose, counts, axis=0))
    n = len(joint_types)
    return Plan(tuple(joint_types), np.concatenate(labels) if labels else np.zeros(0, int),
                np.concatenate(poses) if poses else np.zeros((0, n)))  # fmt: skip
