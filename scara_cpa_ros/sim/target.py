"""The true target as the simulated tracker knows it: samples of where it was, interpolated at any instant
between them (no ROS)."""

from __future__ import annotations

from collections import deque

import numpy as np

KEPT_NS = 5_000_000_000
"""Samples older than this, before the newest, are forgotten (a loaded tracker may be this late with its
continuous readings)."""


class TargetTrack:
    """Samples of the true target (stamp ns, position m), in time order, for the last KEPT_NS."""

    def __init__(self) -> None:
        self._batches: deque[tuple[np.ndarray, np.ndarray]] = deque()

    def add(self, stamps_ns: np.ndarray, p: np.ndarray) -> None:
        """A batch of samples, later than those before it (an earlier or repeated one is ignored)."""
        if len(stamps_ns) and (not self._batches or stamps_ns[0] > self.latest_ns):
            self._batches.append((np.asarray(stamps_ns, np.int64), np.asarray(p, float).reshape(-1, 3)))
        while len(self._batches) > 1 and self._batches[0][0][-1] < self.latest_ns - KEPT_NS:
            self._batches.popleft()

    @property
    def earliest_ns(self) -> int:
        """The instant of the oldest sample still held; 0 before any."""
        return int(self._batches[0][0][0]) if self._batches else 0

    @property
    def latest_ns(self) -> int:
        """The instant of the newest sample; 0 before any."""
        return int(self._batches[-1][0][-1]) if self._batches else 0

    def at(self, stamps_ns: np.ndarray) -> np.ndarray:
        """(n, 3) where the target was at the instants stamps_ns (n,): linear between samples, the first or
        last sample outside them."""
        stamps = np.concatenate([t for t, _ in self._batches])
        p = np.concatenate([p for _, p in self._batches])
        since = (stamps - stamps[0]).astype(float)
        at = (np.asarray(stamps_ns, np.int64) - stamps[0]).astype(float)
        return np.column_stack([np.interp(at, since, p[:, k]) for k in range(3)])
