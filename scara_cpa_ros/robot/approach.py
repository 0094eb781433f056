"""Each joint's direction of approach to a stop, the side of its lost motion unless its settling took it back, and
its travel since its last reversal."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from scara_cpa_ros.model.vector_model import REVOLUTE

REVERSAL_RAD = 5e-5
"""A revolute joint whose encoder goes back against its approach by more than this while it settles (an
overshoot's return) has taken its lost motion partly back, by how much no calibration says (over a harmonic
drive's take-up travel of 1-3 mrad, 50 urad takes back 3-10 % of it; the simulated arm settles back some 1.35 times
its overshoot of 0.3 % of the move: 50 urad after a move of 0.7 deg, its whole take-up after one of 30 deg): its
side is not known."""
REVERSAL_M = 5e-6
"""The same for a prismatic joint (5 um; the simulated quill's take-up travel is 0.2 mm)."""
LONG_LEG_RAD = 0.0175
"""A revolute joint's travel since its last reversal is told only where the travel before that reversal was
this long at least (1 deg: over a harmonic drive's take-up of 1-3 mrad, 6 times the longest; the lost motion
then stood at its side within 0.3 %), so that the reversal started from the side taken up."""
LONG_LEG_M = 1.75e-3
"""The same for a prismatic joint (1.75 mm, some 9 times the simulated quill's take-up travel)."""


class ApproachSides:
    """Each joint's direction of approach: +1 it came to its value from below (the last commanded move that took
    it beyond its position tolerance went up), -1 from above, 0 not known (no such move yet, or its encoder went
    back against that direction by more than REVERSAL_RAD or REVERSAL_M since the move was commanded)."""

    def __init__(self, joint_types: Sequence[str]) -> None:
        self._reversal = np.array([REVERSAL_RAD if kind == REVOLUTE else REVERSAL_M for kind in joint_types])
        self._long = np.array([LONG_LEG_RAD if kind == REVOLUTE else LONG_LEG_M for kind in joint_types])
        self._sides = np.zeros(len(joint_types))
        self._leg = np.full(len(joint_types), np.nan)
        """Per joint, the commanded travel on its side since it last came from the other (NaN not known)."""
        self._before = np.full(len(joint_types), np.nan)
        """Per joint, the commanded travel of the leg before that reversal (NaN not known)."""
        self._farthest = np.full(len(joint_types), -np.inf)
        """Per joint, how far along its side its encoder has come since the command (side times value)."""
        self._back = np.zeros(len(joint_types))
        """Per joint, the most its encoder has come back against its side since then."""

    def commanded(self, start: np.ndarray, goal: np.ndarray, tolerance: np.ndarray) -> None:
        """A move commanded from the joint values `start` to `goal`: a joint it takes beyond its `tolerance`
        comes from that side; another keeps its side, or that it is not known."""
        travel = np.asarray(goal, dtype=float) - np.asarray(start, dtype=float)
        moved = np.abs(travel) >= tolerance
        reversed_ = moved & (np.sign(travel) != self._sides)
        self._before = np.where(reversed_, np.where(self._sides != 0, self._leg, np.nan), self._before)
        # A move within the tolerance against the side leaves the travel since the reversal not known.
        along = np.where(np.sign(travel) == self._sides, np.abs(travel), np.where(travel == 0, 0.0, np.nan))
        self._leg = np.where(reversed_, np.abs(travel), self._leg + along)
        self._sides = np.where(moved, np.sign(travel), self._sides)
        self._farthest = np.where(moved, self._sides * np.asarray(start, dtype=float), self._farthest)
        self._back = np.where(moved, 0.0, self._back)

    def reached(self, q: np.ndarray) -> None:
        """The joints' encoders read q."""
        along = self._sides * np.asarray(q, dtype=float)
        self._farthest = np.maximum(self._farthest, along)
        self._back = np.maximum(self._back, self._farthest - along)

    @property
    def sides(self) -> tuple[float, ...]:
        return tuple(float(s) for s in np.where(self._back > self._reversal, 0.0, self._sides))

    @property
    def travels(self) -> tuple[float, ...]:
        """Each joint's commanded travel since its last reversal (rad, m): NaN where its side is not known, or
        the leg before the reversal was shorter than LONG_LEG_RAD or LONG_LEG_M, or not known."""
        known = (np.asarray(self.sides) != 0) & (self._before >= self._long)
        return tuple(float(t) for t in np.where(known, self._leg, np.nan))


def recorded_approach(
    poses: np.ndarray, joint_types: Sequence[str], tolerance: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(N, n) each joint's side and (N, n) its travel since its last reversal, as the sequencer records them
    at stops commanded one after another at `poses` (N, n) from where the robot was before the first (not
    known), for a robot that settles without going back."""
    approach = ApproachSides(joint_types)
    sides, travels = np.zeros_like(poses, dtype=float), np.full_like(poses, np.nan, dtype=float)
    for i in range(1, len(poses)):
        approach.commanded(poses[i - 1], poses[i], tolerance)
        sides[i], travels[i] = approach.sides, approach.travels
    return sides, travels
