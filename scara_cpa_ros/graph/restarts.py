"""Which node that stopped mid-campaign is started again, and where it picks up from (no ROS)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from scara_cpa_ros.errors import ScaraCpaError

MOST_RESTARTS = 3
"""Restarts of one node in a campaign; one more means it will not run."""
RESUMED = {"recorder": {"resume": True}, "sequencer": {"autostart": True}}
"""What a node started again is given beside its parameters: the recorder continues its bag, the sequencer
its progress file (the identification node reads what the bag holds so far; the simulators start afresh)."""


@dataclass
class Restarts:
    logs: Path
    calibration: Path
    counts: dict[str, int] = field(default_factory=dict)

    def after(self, node: str, returncode: int) -> dict[str, object]:
        """The parameters to change when `node`, which ended with `returncode`, is started again; a
        ScaraCpaError when it is not: it refused its parameters (exit 2), stopped too often, or was the
        verifier (its passes compare with each other: a pose test broken off is not continued)."""
        self.counts[node] = self.counts.get(node, 0) + 1
        if returncode == 2 or self.counts[node] > MOST_RESTARTS:
            raise ScaraCpaError(f"{stopped(node, returncode)} and cannot go on: see {self.logs / node}.log")
        if node == "verifier":
            raise ScaraCpaError(
                f"{stopped(node, returncode)} during the pose test: the calibration is kept in "
                f"{self.calibration}; run the campaign again to verify (see {self.logs}/verifier.log)"
            )
        return dict(RESUMED.get(node, {}))


def stopped(node: str, returncode: int) -> str:
    """`node <name> stopped (<how>)`."""
    how = f"killed by signal {-returncode}" if returncode < 0 else f"exit code {returncode}"
    return f"node {node} stopped ({how})"
