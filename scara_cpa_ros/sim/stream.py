"""The simulated tracker's continuous mode: which readings are due, which are lost, when the beam breaks (no
ROS)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.sim.target import TargetTrack
from scara_cpa_ros.stamps import NS_PER_S

BREAK_WITHIN_NS = NS_PER_S
"""A run's beam break, if it has one, comes at an instant drawn uniformly in its first second."""


@dataclass(frozen=True)
class Due:
    """What a look at the stream gives: the instants of the readings to publish (robot clock, ns), how many
    readings were lost (their instants older than any true position the tracker still holds), and whether the
    beam broke just now."""

    stamps_ns: np.ndarray
    lost: int
    broke: bool


class ContinuousStream:
    """Readings at `rate_hz` from when the mode is switched on to when it is switched off, each as soon as the
    true target at its instant is known (the tracker waits for a late simulator rather than skips readings, and
    goes on with those it took before it was switched off); the beam of a run breaks with `break_probability`
    and the stream stops there until the mode is switched off and on again (the target found again)."""

    def __init__(self, rate_hz: float, break_probability: float) -> None:
        self.spacing_ns = NS_PER_S / rate_hz
        self.break_probability = break_probability
        self.on = False
        self._next_ns = 0
        self._off_ns: int | None = None
        """When the mode was switched off (None: on, or nothing left to publish)."""
        self._break_ns: int | None = None
        self.broken = False

    @property
    def active(self) -> bool:
        """On, or off with readings taken before still to publish."""
        return self.on or self._off_ns is not None

    def switch(self, on: bool, now_ns: int, rng: np.random.Generator) -> None:
        if on and not self.on:
            self._next_ns, self._off_ns = now_ns, None
            broken = rng.random() < self.break_probability
            self._break_ns = now_ns + int(rng.uniform(0, BREAK_WITHIN_NS)) if broken else None
            self.broken = False
        elif not on and self.on:
            self._off_ns = None if self.broken else now_ns
        self.on = on

    def due(self, now_ns: int, track: TargetTrack) -> Due:
        """The readings due since the last look, up to now and to the newest true position known."""
        if not self.active or self.broken or not track.latest_ns:
            return Due(np.zeros(0, dtype=np.int64), 0, False)
        until = min(now_ns, track.latest_ns, self._off_ns if self._off_ns is not None else now_ns)
        broke = self._break_ns is not None and until >= self._break_ns
        if broke:
            assert self._break_ns is not None
            until, self.broken = self._break_ns - 1, True
        count = int((until - self._next_ns) // self.spacing_ns) + 1 if until >= self._next_ns else 0
        stamps = self._next_ns + np.round(np.arange(count) * self.spacing_ns).astype(np.int64)
        if count:
            self._next_ns = int(stamps[-1] + round(self.spacing_ns))
        if self._off_ns is not None and self._next_ns > self._off_ns:
            self._off_ns = None  # all it took is published
        held = stamps >= track.earliest_ns
        return Due(stamps[held], int(np.count_nonzero(~held)), broke)
