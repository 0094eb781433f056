"""The ISO 9283 pose test's procedure: its stops (a lead-in, then cycles P1-P5) and its two passes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.sequencing.plan import Plan
from scara_cpa_ros.verification.positions import PoseTestPositions

STANDARD = "ISO 9283:1998"
PASSES = ("nominal", "compensated")
"""Commanded with the nominal geometry, as a controller without calibration does; then through the compensator."""
REPORTED = {"nominal": "before", "compensated": "after"}
STREAM_CYCLES = 3
"""ISO 9283 (6.9) measures stabilisation time and overshoot over three cycles; accuracy and repeatability over 30."""
DEFAULT_CYCLES = 30
DEFAULT_BAND_M = 1e-4
"""The band about the attained position for overshoot and stabilisation (the standard leaves it to the maker)."""


@dataclass(frozen=True)
class PoseTest:
    """A lead-in stop at P5, so that every approach of P1 comes from P5, then `cycles` cycles P1-P5."""

    positions: PoseTestPositions
    cycles: int = DEFAULT_CYCLES

    def __len__(self) -> int:
        return 1 + len(self.positions.names) * self.cycles

    def stop(self, k: int) -> tuple[int, int]:
        """(cycle, position index) of stop k (0-based); cycle 0 is the lead-in."""
        if k == 0:
            return 0, len(self.positions.names) - 1
        return (k - 1) // len(self.positions.names) + 1, (k - 1) % len(self.positions.names)

    def plan(self, q: np.ndarray, joint_types: tuple[str, ...]) -> Plan:
        """The stops as a plan whose stop k goes to q[position of k]; its sweep labels are the positions 1-5."""
        order = [self.stop(k)[1] for k in range(len(self))]
        return Plan(tuple(joint_types), np.array(order) + 1, np.asarray(q, float)[order])

    def streamed(self, k: int) -> bool:
        """Whether the approach of stop k is recorded continuously (the first STREAM_CYCLES cycles)."""
        return self.stop(k)[0] <= STREAM_CYCLES
