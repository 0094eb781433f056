"""The stopped-robot rule: when a commanded pose may be measured."""

from __future__ import annotations

import numpy as np

from scara_cpa_ros.stamps import NS_PER_S


class StandstillDetector:
    """Stopped means: every joint within its tolerance of the goal and slower than its threshold,
    without interruption, for the dwell time; only samples stamped after the command count."""

    def __init__(self, speed_threshold: np.ndarray, position_tolerance: np.ndarray, dwell_ns: int) -> None:
        self.speed_threshold = np.asarray(speed_threshold, float)
        self.position_tolerance = np.asarray(position_tolerance, float)
        self.dwell_ns = int(dwell_ns)
        self.goal: np.ndarray | None = None
        self.since_ns = 0
        self.still_since_ns: int | None = None
        self.stopped = False
        self._last: tuple[int, np.ndarray] | None = None

    def reset(self, goal: np.ndarray, command_ns: int) -> None:
        self.goal = np.asarray(goal, float)
        self.since_ns = command_ns
        self.still_since_ns = None
        self.stopped = False

    def update(self, stamp_ns: int, q: np.ndarray, v: np.ndarray) -> bool:
        """Feeds one joint state (v empty when the robot reports no velocities); returns whether the
        robot is stopped now."""
        q, v = np.asarray(q, float), np.asarray(v, float)
        last, self._last = self._last, (stamp_ns, q)
        if len(v) == 0 and last is not None and stamp_ns > last[0] and len(last[1]) == len(q):
            # A driver that publishes no velocities: the speed between two samples stands in for it.
            v = (q - last[1]) / ((stamp_ns - last[0]) / NS_PER_S)
        if self.goal is None or stamp_ns < self.since_ns:
            return False
        still = (
            len(q) == len(self.goal)
            and len(v) == len(self.goal)
            and bool(np.all(np.abs(v) < self.speed_threshold))
            and bool(np.all(np.abs(q - self.goal) < self.position_tolerance))
        )
        if not still:
            self.still_since_ns = None
            self.stopped = False
            return False
        if self.still_since_ns is None:
            self.still_since_ns = stamp_ns
        self.stopped = stamp_ns - self.still_since_ns >= self.dwell_ns
        return self.stopped
