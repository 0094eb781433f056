"""The simulated laser tracker's own decisions, free of ROS: a measurement's beam break or target out of view,
its reading once where the target was at its instant is known, re-seating, lost readings, and the
continuous mode's readings due."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.sim.instruments import InstrumentClock, TrackerNoise
from scara_cpa_ros.sim.stream import ContinuousStream, Due
from scara_cpa_ros.sim.target import TargetTrack


@dataclass(frozen=True)
class MeasuredPoint:
    """A measurement's reading: its stamp on the tracker's clock, the point (m) and the covariance the tracker
    states for it (m^2), tracker frame."""

    stamp_ns: int
    p_tracker: np.ndarray
    covariance: np.ndarray


@dataclass(frozen=True)
class TrackerSettings:
    """What the simulated tracker is: its noise and clock, how often a beam breaks, how long a measurement
    takes, how far a target may come back to count as re-seated, and how late the truth may come."""

    noise: TrackerNoise
    clock: InstrumentClock
    beam_break_probability: float
    measurement_ns: int
    reseat_radius_m: float
    max_target_age_ns: int
    continuous_rate_hz: float


class SimulatedTracker:
    """Measures the true target (`target`, fed by the simulated robot) on request and in continuous mode, with
    a real tracker's errors; counts the readings given and lost."""

    def __init__(self, settings: TrackerSettings, rng: np.random.Generator, clock_start_ns: int) -> None:
        self.settings = settings
        self.rng = rng
        self.clock_start_ns = clock_start_ns
        self.target = TargetTrack()
        """Where the target really is, sample by sample."""
        self.continuous = ContinuousStream(settings.continuous_rate_hz, settings.beam_break_probability)
        self.readings = 0
        self.lost = 0
        self._pending: deque[tuple[int, int]] = deque()
        """The instants of the measurements whose reading waits for the true target there, each with the stamp
        the tracker's clock gives it."""
        self._last_measured: np.ndarray | None = None

    def in_view(self, now_ns: int) -> bool:
        """Whether the target's true position is known (a sample younger than max_target_age_ns)."""
        latest = self.target.latest_ns
        return latest > 0 and now_ns - latest <= self.settings.max_target_age_ns

    def beam_breaks(self) -> bool:
        """Whether the beam breaks during a measurement asked now (counted as a reading lost)."""
        broke = bool(self.rng.random() < self.settings.beam_break_probability)
        self.lost += broke
        return broke

    def measured(self, start_ns: int) -> int:
        """A measurement that started at `start_ns` and ended with the target in view: its stamp, the middle of
        its window on the tracker's clock (a fast point averages its window's samples); its reading comes once
        the truth there is known (readings_due)."""
        instant = start_ns + self.settings.measurement_ns // 2
        stamp = int(self.stamped(np.array([instant]))[0])
        self._pending.append((instant, stamp))
        return stamp

    def readings_due(self, now_ns: int) -> list[MeasuredPoint]:
        """Each measurement's reading whose instant the truth now covers; one that waited longer than
        max_target_age_ns after its measurement's end is lost."""
        settings = self.settings
        while (
            self._pending and now_ns - (self._pending[0][0] + settings.measurement_ns // 2) > settings.max_target_age_ns
        ):
            self._pending.popleft()
            self.lost += 1
        out = []
        while self._pending and self._pending[0][0] <= self.target.latest_ns:
            instant, stamp = self._pending.popleft()
            truth = self.target.at(np.array([instant]))[0]
            # Measuring the pose measured last again means the target was taken out and put back in its nest
            # (a plan's repeats); coming back to a pose after others (a pose test's cycles) does not.
            last = self._last_measured
            reseated = last is not None and bool(np.linalg.norm(truth - last) < settings.reseat_radius_m)
            self._last_measured = truth
            p = settings.noise.measure(truth[None, :], np.array([reseated]), self.rng)[0]
            out.append(MeasuredPoint(stamp, p, settings.noise.covariance(p[None, :])[0]))
            self.readings += 1
        return out

    def stamped(self, true_ns: np.ndarray) -> np.ndarray:
        """The stamps the tracker's clock gives the instants `true_ns` (ns)."""
        return self.settings.clock.stamps(true_ns, self.clock_start_ns, self.rng)

    def readings_at(self, stamps_ns: np.ndarray) -> np.ndarray:
        """(n, 3) readings of where the target was at the instants `stamps_ns` (a stream's: never re-seated)."""
        if not len(stamps_ns):
            return np.zeros((0, 3))
        return self.settings.noise.measure(self.target.at(stamps_ns), np.zeros(len(stamps_ns), dtype=bool), self.rng)

    def switch_continuous(self, on: bool, now_ns: int) -> None:
        self.continuous.switch(on, now_ns, self.rng)

    def continuous_due(self, now_ns: int) -> tuple[Due, np.ndarray, np.ndarray]:
        """The continuous mode's readings due now: what the stream says of them (lost, a beam break), their
        stamps on the tracker's clock (ns) and the readings (n, 3)."""
        due = self.continuous.due(now_ns, self.target)
        self.lost += due.lost
        if not len(due.stamps_ns):
            return due, np.zeros(0, dtype=np.int64), np.zeros((0, 3))
        return due, self.stamped(due.stamps_ns), self.readings_at(due.stamps_ns)
