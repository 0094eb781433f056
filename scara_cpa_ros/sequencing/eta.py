"""The campaign's pace and time left, from the time it spends on its stops and sweeps (pauses not counted)."""

from __future__ import annotations

from scara_cpa_ros.stamps import NS_PER_S


class EtaClock:
    """Counts the time the campaign runs (moving, measuring, sweeping: its owner says when), not the time it is
    paused or waiting; the pace is the mean time of an item (a stop, a sweep) measured since it was made."""

    def __init__(self) -> None:
        self.now_ns: int | None = None
        """The last time it was told (None before the first)."""
        self._running_ns = 0
        self._at_finish_ns = 0
        self._at_start_ns = 0
        self._finished = 0

    def advance(self, now_ns: int, running: bool) -> None:
        """The time is now_ns; `running`: whether the campaign ran since the last time it was told."""
        if self.now_ns is not None and running:
            self._running_ns += max(0, now_ns - self.now_ns)
        self.now_ns = now_ns

    def started(self) -> None:
        """An item is commanded: the time spent on it counts from now."""
        self._at_start_ns = self._running_ns

    def finished(self) -> None:
        """An item is measured."""
        self._finished += 1
        self._at_finish_ns = self._running_ns

    def pace_s(self) -> float | None:
        """The mean time of an item measured, not counting pauses; None before the first."""
        return self._at_finish_ns / self._finished / NS_PER_S if self._finished else None

    def eta_s(self, left: int) -> float | None:
        """Time left at the pace so far for `left` items, less the time spent on the one under way; None before
        the first item is measured."""
        pace = self.pace_s()
        if pace is None:
            return None
        spent_s = (self._running_ns - self._at_start_ns) / NS_PER_S
        return max(0.0, pace * left - spent_s)
