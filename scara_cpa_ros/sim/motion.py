"""Joint motion of the simulated robot: a smooth move, then a decaying oscillation as it settles."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.robot.description import move_duration


@dataclass(frozen=True)
class MotionLimits:
    max_velocity: np.ndarray
    """(n,) per joint, rad/s or m/s."""
    max_acceleration: np.ndarray
    """(n,) per joint, rad/s^2 or m/s^2."""
    settle_ratio: float = 0.003
    """Overshoot at the end of a move, as a fraction of its length."""
    settle_time_constant_s: float = 0.04
    settle_frequency_hz: float = 12.0


@dataclass(frozen=True)
class JointMove:
    """One commanded move of every joint at once, the joints synchronised to end together.

    The encoders see the joints go from the previous command to this one; the joints really go
    from where they last came to rest to where they come to rest now (the command plus the robot's
    repeatability error). Both then oscillate, decaying, about their end.
    """

    t0: float
    """Start time, s."""
    start: np.ndarray
    """(n,) the previous commanded joint values."""
    goal: np.ndarray
    """(n,) the commanded joint values."""
    true_start: np.ndarray
    """(n,) where the joints really were at t0."""
    true_rest: np.ndarray
    """(n,) where the joints really come to rest."""
    duration: float
    limits: MotionLimits

    @classmethod
    def plan(
        cls, t0: float, start: np.ndarray, goal: np.ndarray, true_start: np.ndarray, true_rest: np.ndarray,
        limits: MotionLimits,
    ) -> JointMove:  # fmt: skip
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        return cls(
            t0,
            start,
            goal,
            np.asarray(true_start, float),
            np.asarray(true_rest, float),
            move_duration(np.abs(goal - start), limits.max_velocity, limits.max_acceleration),
            limits,
        )

    def _state(self, t: float, start: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tau = max(0.0, t - self.t0)
        if self.duration > 0 and tau < self.duration:
            s = tau / self.duration
            fraction, rate = 3 * s * s - 2 * s**3, (6 * s - 6 * s * s) / self.duration
            return start + fraction * (end - start), rate * (end - start)
        lim = self.limits
        settling = tau - self.duration
        omega = 2 * np.pi * lim.settle_frequency_hz
        decay = np.exp(-settling / lim.settle_time_constant_s)
        amplitude = lim.settle_ratio * (self.goal - self.start)
        position = end + amplitude * decay * np.cos(omega * settling)
        velocity = (
            amplitude
            * decay
            * (-omega * np.sin(omega * settling) - np.cos(omega * settling) / lim.settle_time_constant_s)
        )
        return position, velocity

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions and velocities at time t (s) as the encoders see them."""
        return self._state(t, self.start, self.goal)

    def true_state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Where the joints really are, and how fast they move, at time t (s)."""
        return self._state(t, self.true_start, self.true_rest)
