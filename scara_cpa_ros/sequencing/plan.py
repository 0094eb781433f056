"""Campaign plans: the stopped poses of each single-joint sweep, in order, repeats included."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContinuousSweep:
    """One joint swept from `low` to `high` and back at constant `speed` while the tracker streams, the others
    at `home` (SI: rad, m, rad/s, m/s)."""

    joint: int
    home: np.ndarray
    low: float
    high: float
    speed: float
    """> 0."""

    def ends(self, margin: float = 0.0) -> np.ndarray:
        """(2, n): the poses at `low - margin` and `high + margin` (SI), the other joints at home."""
        poses = np.tile(np.asarray(self.home, dtype=float), (2, 1))
        poses[:, self.joint - 1] = (self.low - margin, self.high + margin)
        return poses


STREAM_RATE_HZ = 1000.0
"""A laser tracker's streaming rate: the readings a continuous sweep gives."""
JOINT_STATE_RATE_HZ = 100.0
"""The robot's /joint_states rate a plan is judged at (a 100 Hz ros2_control update rate; scara_sim's)."""


def continuous_poses(sweeps: Sequence[ContinuousSweep], rate_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sweep labels (N,), joint values (N, n) and joint speeds (N, n) of the constant-speed part of each
    sweep, out and back, at the tracker's rate (SI)."""
    labels, q, dq = [], [], []
    for sweep in sweeps:
        values = np.linspace(sweep.low, sweep.high, readings_one_way(sweep, rate_hz))
        for direction in (1.0, -1.0):
            pose = np.tile(np.asarray(sweep.home, dtype=float), (len(values), 1))
            pose[:, sweep.joint - 1] = values if direction > 0 else values[::-1]
            speed = np.zeros_like(pose)
            speed[:, sweep.joint - 1] = direction * sweep.speed
            labels.append(np.full(len(values), sweep.joint))
            q.append(pose)
            dq.append(speed)
    return np.concatenate(labels), np.concatenate(q), np.concatenate(dq)


def readings_one_way(sweep: ContinuousSweep, rate_hz: float) -> int:
    """The readings of the sweep's constant-speed part in one direction, at the tracker's rate."""
    return max(2, round((sweep.high - sweep.low) / sweep.speed * rate_hz))


@dataclass(frozen=True)
class Plan:
    """Poses to stop at and measure: sweep labels (the joint that moves) and joint values, SI; and the
    sweeps measured continuously, the robot moving.

    A pose listed twice in a row is measured twice, the target being re-seated between the two
    (as in the paper's Appendix A).
    """

    joint_types: tuple[str, ...]
    sweep: np.ndarray
    """(N,) int."""
    q: np.ndarray
    """(N, n_joints): rad for revolute joints, m for prismatic ones."""
    continuous: tuple[ContinuousSweep, ...] = ()

    def __len__(self) -> int:
        return len(self.sweep)

    def readings(self, rate_hz: float = STREAM_RATE_HZ) -> int:
        """The readings of its continuous sweeps at the tracker's rate (0 for a stopped-robot plan)."""
        return sum(2 * readings_one_way(sweep, rate_hz) for sweep in self.continuous)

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
