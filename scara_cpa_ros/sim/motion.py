"""Joint motion of the simulated robot: a trajectory followed in time, then a decaying oscillation as it settles."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from scara_cpa_ros.robot.description import move_duration

AT_THE_LIMIT = 0.01
"""A segment timed up to this fraction faster than the limits allow is at the limit, not beyond it: its
planner timed it from a joint state some milliseconds old (the settling robot moves within its tolerance
meanwhile), and time_from_start is rounded to the nanosecond. It is followed at the limits all the same."""
TAKE_UP_RAD = 2e-3
"""The travel (0.11 deg) over which a revolute joint leaving rest takes up the error it came to rest with, and
over which, arriving, it settles into its new one: a rest error is where friction and the transmission's
play let the output stop against the motor (lost motion, not a random walk), so a joint in motion carries
none of it, and a joint that does not move keeps it."""
TAKE_UP_M = 2e-4
"""The same for a prismatic joint (0.2 mm)."""
_TRAVEL_SAMPLES = 32
"""Samples of each segment for the joints' travel along the trajectory."""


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
    take_up: np.ndarray | None = None
    """(n,) per joint, TAKE_UP_RAD or TAKE_UP_M; None: TAKE_UP_RAD for every joint (a revolute arm)."""


@dataclass(frozen=True)
class Waypoint:
    """A trajectory point as JointTrajectoryController takes it: reached at `time` after the start."""

    time: float
    """s after the move's start."""
    q: np.ndarray
    v: np.ndarray


def _hermite(s: np.ndarray, length: np.ndarray, a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]
             ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The cubics through a and b (positions, velocities; one row each), at fractions s (k, 1) of segments of
    `length` (k, 1) s."""
    (qa, va), (qb, vb) = a, b
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    q = h00 * qa + h10 * length * va + h01 * qb + h11 * length * vb
    v = (d00 * qa + d01 * qb) / length + d10 * va + d11 * vb
    return q, v


def _smoothstep(x: np.ndarray) -> np.ndarray:
    return np.asarray(3 * x**2 - 2 * x**3)


@dataclass(frozen=True)
class JointMove:
    """A commanded trajectory of every joint, then the settling about its last point.

    The encoders see the joints go from where they were commanded last through the trajectory's
    points; the joints really go from where they last came to rest to where they come to rest now
    (the last point plus the robot's repeatability error). A joint that travels takes up its old rest error
    in its first take-up travel and settles into the new one in its last (in between it is where its encoder
    says); one that hardly moves goes from one to the other over the move. Both then oscillate, decaying,
    about their end.
    """

    t0: float
    """Start time, s."""
    waypoints: tuple[Waypoint, ...]
    """The start (time 0) and each point, times increasing."""
    true_start: np.ndarray
    """(n,) where the joints really were at t0."""
    true_rest: np.ndarray
    """(n,) where the joints really come to rest."""
    limits: MotionLimits
    stretched: bool = False
    """Whether a segment was slowed to stay within the limits."""

    @property
    def start(self) -> np.ndarray:
        return self.waypoints[0].q

    @property
    def goal(self) -> np.ndarray:
        return self.waypoints[-1].q

    @property
    def duration(self) -> float:
        return self.waypoints[-1].time

    @property
    def at_rest_s(self) -> float:
        """When the settling has died out (below a billionth of its start: 21 time constants), s."""
        return self.t0 + self.duration + 21 * self.limits.settle_time_constant_s

    @classmethod
    def plan(
        cls, t0: float, start: np.ndarray, goal: np.ndarray, true_start: np.ndarray, true_rest: np.ndarray,
        limits: MotionLimits,
    ) -> JointMove:  # fmt: skip
        """A move from rest to rest in the least time the limits allow."""
        start = np.asarray(start, float)
        return cls.follow(t0, start, np.zeros_like(start), [(0.0, goal, None)], true_start, true_rest, limits)

    @classmethod
    def follow(
        cls, t0: float, start: np.ndarray, v_start: np.ndarray,
        points: Sequence[tuple[float, np.ndarray, np.ndarray | None]], true_start: np.ndarray,
        true_rest: np.ndarray, limits: MotionLimits,
    ) -> JointMove:  # fmt: skip
        """Through `points` (time from the start, positions, velocities or None: passed at rest), each
        segment no faster than a move from rest to rest within the limits takes; time 0 for a point
        means as soon as the limits allow."""
        waypoints, stretched = [Waypoint(0.0, np.asarray(start, float), np.asarray(v_start, float))], False
        given_before = 0.0
        for time, q, velocity in points:
            q = np.asarray(q, float)
            least = move_duration(np.abs(q - waypoints[-1].q), limits.max_velocity, limits.max_acceleration)
            given = time - given_before
            stretched |= 0 < given < least * (1 - AT_THE_LIMIT)
            v = np.zeros_like(q) if velocity is None else np.asarray(velocity, float)
            waypoints.append(Waypoint(waypoints[-1].time + max(given, least), q, v))
            given_before = time
        return cls(t0, tuple(waypoints), np.asarray(true_start, float), np.asarray(true_rest, float), limits,
                   stretched)  # fmt: skip

    @cached_property
    def _table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The waypoints' times (m,), positions and velocities (m, n), as arrays."""
        return (np.array([w.time for w in self.waypoints]), np.array([w.q for w in self.waypoints]),
                np.array([w.v for w in self.waypoints]))  # fmt: skip

    def _states(self, t: np.ndarray, true: bool) -> tuple[np.ndarray, np.ndarray]:
        """(m, n) positions and velocities at the times t (m,), s."""
        tau = np.maximum(0.0, np.asarray(t, float) - self.t0)
        q, v = np.empty((len(tau), len(self.goal))), np.empty((len(tau), len(self.goal)))
        moving = tau < self.duration
        if moving.any():
            times, Q, V = self._table
            k = np.searchsorted(times, tau[moving], side="right") - 1  # each instant's segment
            length = (times[k + 1] - times[k])[:, None]
            s = (tau[moving][:, None] - times[k][:, None]) / length
            q[moving], v[moving] = _hermite(s, length, (Q[k], V[k]), (Q[k + 1], V[k + 1]))
            if true:
                leaving, arriving = self._rest_weights(tau[moving])
                q[moving] += leaving * (self.true_start - self.start) + arriving * (self.true_rest - self.goal)
        settled = ~moving
        if settled.any():
            lim = self.limits
            settling = (tau[settled] - self.duration)[:, None]
            omega = 2 * np.pi * lim.settle_frequency_hz
            decay = np.exp(-settling / lim.settle_time_constant_s)
            amplitude = lim.settle_ratio * (self.goal - self.start)
            end = self.true_rest if true else self.goal
            q[settled] = end + amplitude * decay * np.cos(omega * settling)
            v[settled] = (
                amplitude
                * decay
                * (-omega * np.sin(omega * settling) - np.cos(omega * settling) / lim.settle_time_constant_s)
            )
        return q, v

    @cached_property
    def _travel(self) -> tuple[np.ndarray, np.ndarray]:
        """Instants through the move (k,), s after its start, and how far each joint has travelled by them
        (k, n), along the encoders' path."""
        times, Q, V = self._table
        s = np.linspace(0.0, 1.0, _TRAVEL_SAMPLES + 1)[1:, None]
        tau, q = [np.zeros(1)], [Q[:1]]
        for k in range(len(times) - 1):
            length = np.full((len(s), 1), times[k + 1] - times[k])
            tau.append(times[k] + s[:, 0] * length[:, 0])
            q.append(_hermite(s, length, (Q[k : k + 1], V[k : k + 1]), (Q[k + 1 : k + 2], V[k + 1 : k + 2]))[0])
        path = np.vstack(q)
        travelled = np.vstack([np.zeros((1, path.shape[1])), np.cumsum(np.abs(np.diff(path, axis=0)), axis=0)])
        return np.concatenate(tau), travelled

    def _rest_weights(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(m, n) how much of the old rest error and of the new one each joint carries at the instants tau (m,)
        of the move (s after its start)."""
        grid, travelled = self._travel
        n = travelled.shape[1]
        take_up = np.full(n, TAKE_UP_RAD) if self.limits.take_up is None else np.asarray(self.limits.take_up)
        total = travelled[-1]
        s = np.column_stack([np.interp(tau, grid, travelled[:, j]) for j in range(n)])
        done = np.clip(tau / self.duration, 0.0, 1.0)[:, None] * np.ones(n)
        leaving_fraction = np.where(total >= 2 * take_up, np.clip(s / take_up, 0.0, 1.0), done)
        arriving_fraction = np.where(total >= 2 * take_up, np.clip(1 - (total - s) / take_up, 0.0, 1.0), done)
        return 1 - _smoothstep(leaving_fraction), _smoothstep(arriving_fraction)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions and velocities at time t (s) as the encoders see them."""
        q, v = self._states(np.array([t]), true=False)
        return q[0], v[0]

    def states(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(m, n) joint positions and velocities at the times t (m,), s, as the encoders see them."""
        return self._states(np.asarray(t, dtype=float), true=False)

    def true_state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Where the joints really are, and how fast they move, at time t (s)."""
        q, v = self._states(np.array([t]), true=True)
        return q[0], v[0]

    def true_positions(self, t: np.ndarray) -> np.ndarray:
        """(m, n) where the joints really are at the times t (m,), s."""
        return self._states(t, true=True)[0]
