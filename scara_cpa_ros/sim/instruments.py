"""Error models of the instruments: a laser tracker's reading noise, the robot's repeatability, their clocks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.model import REVOLUTE, ReadingNoise


@dataclass(frozen=True)
class TrackerNoise:
    """A laser tracker (Leica AT901 class): noise in range and in its two angles, and the target's
    re-seating error. At 2 m the defaults give about 15 um RMS in 3D, in line with its
    10 um + 5 um/m specification."""

    range_std_m: float = ReadingNoise.range_std_m
    range_std_per_m: float = ReadingNoise.range_std_per_m
    angle_std_rad: float = ReadingNoise.angle_std_rad
    reseat_std_m: float = 8.0e-6
    """Per axis: where the target's centre lands after it is taken out of its nest and put back."""

    def covariance(self, p_tracker: np.ndarray) -> np.ndarray:
        """(N, 3, 3) each reading's covariance at p_tracker (N, 3), m^2, as the tracker states it a priori."""
        return ReadingNoise(self.range_std_m, self.range_std_per_m, self.angle_std_rad).tracker_covariance(p_tracker)

    def measure(self, p_tracker: np.ndarray, reseated: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Readings of the true target positions p_tracker (N, 3), m; reseated (N,) marks re-seated targets."""
        p = p_tracker + reseated[:, None] * rng.normal(0.0, self.reseat_std_m, p_tracker.shape)
        r = np.linalg.norm(p, axis=1)
        azimuth = np.arctan2(p[:, 1], p[:, 0])
        elevation = np.arcsin(p[:, 2] / r)
        n = len(p)
        r = r + rng.normal(0.0, 1.0, n) * (self.range_std_m + self.range_std_per_m * r)
        azimuth = azimuth + rng.normal(0.0, self.angle_std_rad, n)
        elevation = elevation + rng.normal(0.0, self.angle_std_rad, n)
        return np.column_stack(
            [r * np.cos(elevation) * np.cos(azimuth), r * np.cos(elevation) * np.sin(azimuth), r * np.sin(elevation)]
        )


@dataclass(frozen=True)
class RobotRepeatability:
    """Where a stopped joint really is, about its commanded value: a SCARA repeats within about
    +/-0.01 mm at the tool, so about 1e-5 rad on a revolute joint."""

    revolute_std_rad: float = ReadingNoise.revolute_std_rad
    prismatic_std_m: float = ReadingNoise.prismatic_std_m

    def reached(self, q: np.ndarray, joint_types: tuple[str, ...], rng: np.random.Generator) -> np.ndarray:
        std = np.array([self.revolute_std_rad if t == REVOLUTE else self.prismatic_std_m for t in joint_types])
        return np.asarray(q + rng.normal(0.0, 1.0, q.shape) * std)


@dataclass(frozen=True)
class InstrumentClock:
    """The clock an instrument stamps its readings with, against the robot's (the reference): a constant
    offset, a drift, and a random stamping error (std) on each reading. The tracker's clock is never the
    robot's; a joint state broadcaster's stamp has the jitter of the controller's loop."""

    offset_s: float = 0.0
    drift_ppm: float = 0.0
    """Parts per million of the time since `since_ns` (a crystal's is 10-50 ppm)."""
    jitter_s: float = 0.0

    def stamps(self, true_ns: np.ndarray, since_ns: int, rng: np.random.Generator) -> np.ndarray:
        """(n,) int ns: the stamps of readings taken at the robot's instants `true_ns`."""
        true_ns = np.asarray(true_ns, dtype=np.int64)
        lag = self.offset_s + self.drift_ppm * 1e-6 * (true_ns - since_ns) * 1e-9
        if self.jitter_s:
            lag = lag + rng.normal(0.0, self.jitter_s, true_ns.shape)
        return np.asarray(true_ns + np.round(np.asarray(lag) * 1e9).astype(np.int64))
