"""One continuous sweep of a campaign, free of ROS: where its run is, the instants it needs, and its stream's watch."""

from __future__ import annotations

from enum import Enum

import numpy as np

from scara_cpa_ros.robot.trajectory import Point
from scara_cpa_ros.sequencing.continuous import GAP_S, LEAD_S, StreamWatch
from scara_cpa_ros.sequencing.plan import ContinuousSweep
from scara_cpa_ros.sequencing.standstill import Timing
from scara_cpa_ros.stamps import NS_PER_S


class Phase(Enum):
    """Where a run of a continuous sweep is."""

    TO_APPROACH = "to its approach pose"
    TO_START = "to its start"
    STREAM_ON = "switching the tracker's continuous mode on"
    RUNNING = "sweeping"
    AT_REST = "back at its start: streaming the robot at rest"
    STREAM_OFF = "switching the tracker's continuous mode off"
    CHECKING = "waiting for the stream's last readings"


class Due(Enum):
    """What the time asks of a sweep's run (SweepCycle.due)."""

    NOTHING = "nothing"
    JUDGE = "its stream judged"
    SWITCH_OFF = "the stream switched off: at rest long enough"
    SWITCH_AGAIN = "the switch asked again: no reply"
    UNANSWERED = "given up: the tracker answered no switch"
    OVERRUN = "given up: the robot did not finish the sweep"


class SweepCycle:
    """The runs of one continuous sweep: to its approach pose and its start, the tracker's continuous mode on, out
    and back, at rest, the mode off, the stream judged; again while the stream is not whole. Its owner (the
    Sequencer) commands and publishes; this says where the run is and what is due."""

    def __init__(self, sweep: ContinuousSweep) -> None:
        self.sweep = sweep
        self.phase = Phase.TO_START
        self.failed_runs = 0
        """Runs whose stream was not whole."""
        self.watch = StreamWatch()
        """The stream of the run under way."""
        self.switch_tries = 0
        """Switches of the tracker's mode asked again for the run under way."""
        self.past_middle = False
        self.start_ns = 0
        """When the run's trajectory starts (robot's clock)."""
        self.end_ns = 0
        """When the run ended at rest (robot's clock)."""
        self.duration_ns = 0
        """The run's trajectory, from its start to its end at rest."""
        self._since_ns = 0
        """When the switch under way was asked, or the robot came to rest."""
        self._off_ns = 0
        """When the tracker's reply to the switch off came."""

    def to_approach(self) -> None:
        self.phase = Phase.TO_APPROACH

    def to_start(self) -> None:
        self.phase, self.switch_tries = Phase.TO_START, 0

    def switch(self, now_ns: int, on: bool) -> None:
        """The tracker's continuous mode asked on or off (again)."""
        if on:
            self.watch = StreamWatch()
        self.phase, self._since_ns = (Phase.STREAM_ON if on else Phase.STREAM_OFF), now_ns

    def switched_on(self, now_ns: int, points: list[Point]) -> None:
        """The mode is on: the run's trajectory (its points) starts LEAD_S from now."""
        self.phase, self.past_middle = Phase.RUNNING, False
        self.start_ns = now_ns + round(LEAD_S * NS_PER_S)
        self.duration_ns = round(points[-1][0] * NS_PER_S)

    def passes_middle(self, position: np.ndarray) -> bool:
        """Whether this joint state is the run's first past the middle of the range: from then on, the robot
        still at the start pose is the run's end (not "at the far end": the joint is beyond `high` for some
        milliseconds, between two joint states)."""
        sweep = self.sweep
        if self.phase != Phase.RUNNING or self.past_middle or position[sweep.joint - 1] <= (sweep.low + sweep.high) / 2:
            return False
        self.past_middle = True
        return True

    def came_to_rest(self, now_ns: int) -> bool:
        """The robot is still: whether that is the run's end (it was past the middle)."""
        if self.phase != Phase.RUNNING or not self.past_middle:
            return False
        self.phase, self._since_ns = Phase.AT_REST, now_ns
        return True

    def switched_off(self, now_ns: int) -> None:
        self.phase, self._off_ns = Phase.CHECKING, now_ns

    def verdict(self, now_ns: int) -> str | None:
        """The run's stream: '' whole, why not, or None not known yet (StreamWatch.verdict)."""
        # The tracker streamed from before its reply to the switch on (LEAD_S before the start) to after it was
        # asked to switch off (the end): its readings span that, but for the spacing and jitter of their stamps.
        streamed_ns = self.end_ns - (self.start_ns - round(LEAD_S * NS_PER_S))
        return self.watch.verdict(now_ns, self._off_ns, streamed_ns - round(GAP_S * NS_PER_S))

    def due(self, now_ns: int, timing: Timing) -> Due:
        """What the time asks: as long at rest as before the run (the pairing finds the motion's end in the
        readings), a switch's reply within the measure timeout (asked again up to max_retries), the trajectory
        done within the settle timeout."""
        if self.phase == Phase.CHECKING:
            return Due.JUDGE
        if self.phase == Phase.AT_REST:
            if now_ns - self._since_ns < LEAD_S * NS_PER_S:
                return Due.NOTHING
            self.end_ns = now_ns
            return Due.SWITCH_OFF
        if self.phase in (Phase.STREAM_ON, Phase.STREAM_OFF):
            if now_ns - self._since_ns <= timing.measure_timeout_ns:
                return Due.NOTHING
            self.switch_tries += 1
            return Due.UNANSWERED if self.switch_tries > timing.max_retries else Due.SWITCH_AGAIN
        if self.phase == Phase.RUNNING and now_ns - self.start_ns > self.duration_ns + timing.settle_timeout_ns:
            return Due.OVERRUN
        return Due.NOTHING

    @property
    def began(self) -> bool:
        """Whether the run under way has begun (its start published): its end is published if it is cut short."""
        return self.phase in (Phase.RUNNING, Phase.AT_REST, Phase.STREAM_OFF, Phase.CHECKING)
