"""The stopped-robot rule: when a commanded pose may be measured, and its parameters."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.model.vector_model import REVOLUTE
from scara_cpa_ros.parameters import ranged
from scara_cpa_ros.robot.approach import recorded_approach
from scara_cpa_ros.stamps import NS_PER_S

DEFAULT_DWELL_S = 0.1
"""How long the robot must be seen still before a reading, s."""

FAST_POINT_S = 0.5
"""How long a laser tracker's fast point takes (it averages its samples over that time), s: a stop's
measurement, as `campaign` simulates it."""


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
        self.followed = False
        """The joints have moved (beyond their tolerance) since the command, or are at its goal: the robot
        has the command (one sent before the controller discovered its sender never arrives)."""
        self._first: np.ndarray | None = None
        self._last: tuple[int, np.ndarray] | None = None

    def reset(self, goal: np.ndarray, command_ns: int) -> None:
        self.goal = np.asarray(goal, float)
        self.since_ns = command_ns
        self.still_since_ns = None
        self.stopped = False
        self.followed = False
        self._first = None

    def update(self, stamp_ns: int, q: np.ndarray, v: np.ndarray) -> bool:
        """Feeds one joint state (v empty when the robot reports no velocities); returns whether the
        robot is stopped now."""
        q, v = np.asarray(q, float), np.asarray(v, float)
        last, self._last = self._last, (stamp_ns, q)
        if len(v) == 0 and last is not None and stamp_ns > last[0] and len(last[1]) == len(q):
            # A driver that publishes no velocities: the speed between two samples stands in for it.
            v = (q - last[1]) / ((stamp_ns - last[0]) / NS_PER_S)
        if self.goal is None or stamp_ns < self.since_ns or len(q) != len(self.goal):
            return False
        at_goal = bool(np.all(np.abs(q - self.goal) < self.position_tolerance))
        if self._first is None:
            self._first = q
        self.followed |= at_goal or bool(np.any(np.abs(q - self._first) >= self.position_tolerance))
        still = len(v) == len(self.goal) and bool(np.all(np.abs(v) < self.speed_threshold)) and at_goal
        if not still:
            self.still_since_ns = None
            self.stopped = False
            return False
        if self.still_since_ns is None:
            self.still_since_ns = stamp_ns
        self.stopped = stamp_ns - self.still_since_ns >= self.dwell_ns
        return self.stopped


@dataclass(frozen=True)
class Timing:
    """How long a stop may take, and how often the sequencer repeats itself, ns."""

    settle_timeout_ns: int = 5 * NS_PER_S
    measure_timeout_ns: int = 2 * NS_PER_S
    max_retries: int = 5
    """Lost readings in a row at one stop before the campaign pauses for the tracker."""
    resend_ns: int = NS_PER_S // 2
    """A command not yet followed is sent again this often (one sent during discovery can be lost)."""
    tracker_probe_ns: int = 2 * NS_PER_S
    """While paused for a silent tracker, it is asked again this often."""
    status_period_ns: int = NS_PER_S // 2
    robot_silence_ns: int = NS_PER_S // 2
    """No joint state for this long: the robot is gone (a driver restarting), and the settle timeout waits
    for it to come back rather than counts against it."""


def recorded_at_stops(q: np.ndarray, joint_types: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(N, n) each joint's side and travel since its last reversal as the sequencer, with the default
    stopped-robot rule's tolerances, records them at stops commanded one after another at q (N, n), for a robot
    that settles without going back (robot.approach.recorded_approach)."""
    return recorded_approach(q, joint_types, StoppedRobotRule().detector(joint_types).position_tolerance)


@dataclass(frozen=True)
class StoppedRobotRule:
    """The parameters of the stopped-robot rule, as the nodes that measure stops (sequencer, verifier)
    declare them: SI, each with its range."""

    speed_threshold_rad_s: float = ranged(2e-3, 1e-9, 10.0)
    speed_threshold_m_s: float = ranged(1e-3, 1e-9, 10.0)
    position_tolerance_rad: float = ranged(1e-4, 1e-9, 1.0)
    position_tolerance_m: float = ranged(1e-4, 1e-9, 1.0)
    dwell_s: float = ranged(DEFAULT_DWELL_S, 0.0, 60.0)
    settle_timeout_s: float = ranged(5.0, 0.01, 3600.0)
    measure_retries: int = ranged(5, 0, 100)
    measure_timeout_s: float = ranged(2.0, 0.01, 600.0)

    def detector(self, joint_types: tuple[str, ...]) -> StandstillDetector:
        revolute = np.array([t == REVOLUTE for t in joint_types])
        return StandstillDetector(
            np.where(revolute, self.speed_threshold_rad_s, self.speed_threshold_m_s),
            np.where(revolute, self.position_tolerance_rad, self.position_tolerance_m),
            round(self.dwell_s * NS_PER_S),
        )

    def timing(self) -> Timing:
        return Timing(
            settle_timeout_ns=round(self.settle_timeout_s * NS_PER_S),
            measure_timeout_ns=round(self.measure_timeout_s * NS_PER_S),
            max_retries=self.measure_retries,
        )
