"""The campaign as a state machine, free of ROS: events in, actions out.

Its node feeds it joint states, the tracker's measure and continuous-mode replies, readings, the stream's
batches, ticks (with the time) and the operator's start, pause, resume and abort; each returns the actions
to take: command a pose or a continuous sweep, ask the tracker to measure or to stream, tie a reading to its
pose, publish a sweep's start and end, publish the status, log a line, answer. The plan's stops come first,
then its continuous sweeps, each swept again while its stream is not whole.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import assert_never

import numpy as np

from scara_cpa_ros.errors import ProgressFileError
from scara_cpa_ros.robot.approach import ApproachSides
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.robot.trajectory import Point
from scara_cpa_ros.sequencing.continuous import Event, SweepEvent, approach_pose, start_pose, sweep_trajectory
from scara_cpa_ros.sequencing.eta import EtaClock
from scara_cpa_ros.sequencing.plan import ContinuousSweep, Plan
from scara_cpa_ros.sequencing.progress import SweptRun, TiedStop
from scara_cpa_ros.sequencing.standstill import StandstillDetector, Timing
from scara_cpa_ros.sequencing.status import SequencerStatus, State
from scara_cpa_ros.sequencing.sweep_cycle import Due, Phase, SweepCycle
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.status import Answer, Level, Log

_RECENT_READINGS = 20
_RUNNING = (State.MOVING, State.MEASURING, State.READING, State.SWEEPING)


@dataclass(frozen=True)
class CommandPose:
    q: tuple[float, ...]
    """SI, in the plan's joint order."""


@dataclass(frozen=True)
class RequestMeasurement:
    request: int
    """Hand it back with the reply: a reply to an older request is ignored."""


@dataclass(frozen=True)
class SwitchContinuous:
    """The tracker's continuous mode on or off."""

    on: bool
    request: int
    """Hand it back with the reply: a reply to an older request is ignored."""


@dataclass(frozen=True)
class CommandSweep:
    points: list[Point]
    """The sweep's trajectory, in the plan's joint order (sequencing.continuous.sweep_trajectory)."""
    start_ns: int
    """When its times start (the trajectory's header stamp), on the robot's clock."""


@dataclass(frozen=True)
class TiePose:
    tied: TiedStop


Action = (
    CommandPose
    | RequestMeasurement
    | SwitchContinuous
    | CommandSweep
    | SweepEvent
    | TiePose
    | SequencerStatus
    | Log
    | Answer
)


class Sequencer:
    """Commands each stop of the plan, waits until the robot is still, measures, ties, goes on; then sweeps
    each continuous sweep out and back while the tracker streams."""

    def __init__(
        self,
        plan: Plan,
        detector: StandstillDetector,
        timing: Timing | None = None,
        done: Sequence[TiedStop] = (),
        save_progress: Callable[[Sequence[TiedStop], Sequence[SweptRun]], None] | None = None,
        robot: RobotDescription | None = None,
        campaign_id: str = "",
        swept: Sequence[SweptRun] = (),
    ) -> None:
        """`robot` (its limits time the continuous sweeps) is needed for a plan that has some. A restart
        resumes after the stops `done` and the continuous sweeps `swept` whole (its progress file's)."""
        if plan.continuous and robot is None:
            raise ValueError("a plan with continuous sweeps needs its robot")
        if len(swept) > len(plan.continuous) or (swept and len(done) < len(plan)):
            raise ProgressFileError("the progress file's continuous sweeps are not the plan's: remove it to start over")
        self.plan = plan
        self.robot = robot
        self.campaign_id = campaign_id
        self.swept_runs = list(swept)
        self._cycle: SweepCycle | None = None
        """The continuous sweep under way."""
        self._goal: tuple[float, ...] = ()
        self.detector = detector
        self.timing = timing or Timing()
        self.done = list(done)
        self._save_progress = save_progress
        self.state = State.WAITING
        self.level = Level.OK
        self.detail = f"for the start; {self._where()} next"
        self.started = False
        self.lost_readings = 0
        self._tries = 0
        self._request = 0
        self._command_ns = 0
        self._sent_ns = 0
        self._request_ns = 0
        self._probe_ns = 0
        self._status_ns: int | None = None
        self._reading_stamp: int | None = None
        self._reply_ns = 0
        self._heard_ns = 0
        """When the last joint state came (this clock)."""
        """When the tracker's reply came (this clock): its reading was taken before."""
        self._still_after_reading = False
        self._unfollowed = False
        """The robot has not followed the move under way within the settle timeout (a WARN): its time to settle
        starts once it does."""
        self._tracker_lost = False
        self._readings: OrderedDict[int, None] = OrderedDict()
        self._position: np.ndarray | None = None
        """The joints' last reported values (where a commanded move starts)."""
        self._approach = ApproachSides(plan.joint_types)
        """Each joint's direction of approach to where it is going (TiedStop.approach)."""
        self._clock = EtaClock()
        """The time spent on stops and sweeps measured by this run, pauses not counted: the pace and the ETA."""

    # --- what it is at --------------------------------------------------------------------
    @property
    def swept(self) -> int:
        """Continuous sweeps done: the index of the sweep under way."""
        return len(self.swept_runs)

    @property
    def stop(self) -> int:
        """Stops done: the index of the stop under way."""
        return len(self.done)

    def pace_s(self) -> float | None:
        """The mean time of a stop or sweep measured by this run, not counting pauses; None before the first."""
        return self._clock.pace_s()

    def eta_s(self) -> float | None:
        """Time left at the pace so far (EtaClock.eta_s); None before the first stop of this run is done."""
        return self._clock.eta_s(self._items - self.stop - self.swept)

    def status(self) -> SequencerStatus:
        return SequencerStatus(
            self.state, self.detail, self.level, self.stop + self.swept, self._items, self.lost_readings, self.eta_s()
        )

    @property
    def _items(self) -> int:
        """Stops and continuous sweeps: what the status counts."""
        return len(self.plan) + len(self.plan.continuous)

    def _sweep(self) -> ContinuousSweep:
        return self.plan.continuous[self.swept]

    @property
    def _run(self) -> SweepCycle:
        """The continuous sweep under way (made when it is first commanded)."""
        assert self._cycle is not None
        return self._cycle

    def _where(self) -> str:
        if self.stop < len(self.plan):
            return f"stop {self.stop + 1} of {len(self.plan)} (sweep {self.plan.sweep[self.stop]})"
        if self.swept < len(self.plan.continuous):
            return f"continuous sweep {self.swept + 1} of {len(self.plan.continuous)} (joint {self._sweep().joint})"
        return f"all {len(self.plan)} stops measured"

    # --- events ---------------------------------------------------------------------------
    def startup(self, now_ns: int) -> list[Action]:
        """Once, before any other event: after a restart, the last tie again (it may not have left)."""
        self._status_ns = now_ns
        out: list[Action] = []
        if self.done:
            out.append(TiePose(self.done[-1]))
            out.append(Log(Level.OK, f"resuming at {self._where()}"))
        return [*out, self.status()]

    def start(self, now_ns: int) -> list[Action]:
        self._advance_clock(now_ns)
        if self.state in (State.DONE, State.ABORTED):
            return [Answer(False, f"the campaign is {self.state.value}: start a new sequencer")]
        self.started = True
        out: list[Action] = [Answer(True, "started")]
        if self.state == State.PAUSED:
            out += self._resume()
        elif self.state == State.WAITING:
            out += self._set(State.WAITING, f"for the robot and the tracker; {self._where()} next", log=False)
        return out

    def pause(self, now_ns: int) -> list[Action]:
        """Pauses now; the stop under way is commanded and measured again on resume."""
        self._advance_clock(now_ns)
        if self.state in (State.DONE, State.ABORTED):
            return [Answer(False, f"the campaign is {self.state.value}: nothing to pause")]
        self._tracker_lost = False  # the operator resumes now, not the tracker's return
        ended = self._cut_sweep(now_ns)
        self._request += 1
        out = self._set(State.PAUSED, f"{self._where()}: paused by request", Level.WARN)
        return [Answer(True, self.state.value), *ended, *out]

    def resume(self, now_ns: int) -> list[Action]:
        self._advance_clock(now_ns)
        if self.state != State.PAUSED:
            return [Answer(True, self.state.value)]
        out = self._resume()
        return [Answer(True, self.state.value), *out]

    def abort(self, now_ns: int) -> list[Action]:
        self._advance_clock(now_ns)
        if self.state in (State.DONE, State.ABORTED):
            return [Answer(False, f"the campaign is {self.state.value}: nothing to abort")]
        stop = min(self.stop + 1, len(self.plan))
        ended = self._cut_sweep(now_ns)
        out = self._set(State.ABORTED, f"aborted by request at stop {stop} of {len(self.plan)}", Level.ERROR)
        return [Answer(True, "aborted"), *ended, *out]

    def tick(self, now_ns: int, robot_ready: bool, tracker_ready: bool) -> list[Action]:
        """The passing of time: robot_ready when the robot listens to commands, tracker_ready when
        the tracker's measure service is there."""
        self._advance_clock(now_ns)
        out: list[Action] = []
        timing = self.timing
        if self.state == State.WAITING and self.started and robot_ready and tracker_ready:
            out += self._command_or_finish(now_ns)
        elif self.state == State.MOVING:
            if now_ns - self._sent_ns > timing.resend_ns:
                out += self._send_command(now_ns)  # the robot ignores a repeat of its current goal
            silent = now_ns - self._heard_ns > timing.robot_silence_ns
            if silent and self.level == Level.OK:
                out += self._set(State.MOVING, f"{self._where()}: no joint state: waiting for the robot", Level.WARN)
            late = not silent and now_ns - self._command_ns > timing.settle_timeout_ns
            if late and self.detector.followed:
                out += self._set(
                    State.PAUSED,
                    f"{self._where()}: the robot did not settle within {timing.settle_timeout_ns / NS_PER_S:g} s; "
                    "nothing measured; resume to try again",
                    Level.ERROR,
                )
            elif late and not self._unfollowed:
                self._unfollowed = True
                detail = f"{self._where()}: the robot does not follow the command: sending it again, waiting for it"
                out += self._set(State.MOVING, detail, Level.WARN)
        elif self.state == State.MEASURING and now_ns - self._request_ns > timing.measure_timeout_ns:
            out += self._retry(now_ns, f"the tracker did not answer within {timing.measure_timeout_ns / NS_PER_S:g} s")
        elif self.state == State.READING and now_ns - self._request_ns > timing.measure_timeout_ns:
            out += self._retry(now_ns, "the tracker's reading did not arrive")
        elif self.state == State.SWEEPING:
            out += self._sweep_tick(now_ns)
        elif self.state == State.PAUSED and self._tracker_lost and now_ns - self._probe_ns > timing.tracker_probe_ns:
            self._probe_ns = now_ns
            if tracker_ready and self.detector.stopped:
                out.append(Log(Level.OK, f"stop {self.stop + 1}: asking the tracker again"))
                out += self._measure(now_ns)
            elif not self.detector.stopped:
                out += self._send_command(now_ns)  # the robot left the stop's pose (a driver restarted): back
        if self._status_ns is None or now_ns - self._status_ns >= timing.status_period_ns:
            out.append(self._publish_status(now_ns))
        return out

    def joint_state(
        self, now_ns: int, stamp_ns: int, position: Sequence[float] | np.ndarray, velocity: Sequence[float] | np.ndarray
    ) -> list[Action]:
        """A joint state of the plan's joints, in the plan's order."""
        self._advance_clock(now_ns)
        back: list[Action] = []
        if self.state == State.MOVING and now_ns - self._heard_ns > self.timing.robot_silence_ns:
            self._command_ns = max(self._command_ns, now_ns)  # back after a silence: its time to settle anew
            if self.level == Level.WARN:
                back = self._set(State.MOVING, f"{self._where()}: the robot answers again")
        self._heard_ns = now_ns
        self._position = np.asarray(position, dtype=float)
        if len(self._position) == len(self.plan.joint_types):
            self._approach.reached(self._position)
        if self.state == State.SWEEPING and self._run.passes_middle(self._position):
            self.detector.reset(np.asarray(self._goal), now_ns)  # the start pose again: the run's end
        stopped = self.detector.update(stamp_ns, np.asarray(position), np.asarray(velocity))
        if self._unfollowed and self.detector.followed:
            self._unfollowed = False
            self._command_ns = max(self._command_ns, now_ns)  # its time to settle from when it follows
            back += self._set(State.MOVING, f"{self._where()}: the robot follows the command")
        if self.state == State.MOVING and stopped:
            if self.stop < len(self.plan):
                return [*back, *self._measure(now_ns)]
            if self._run.phase == Phase.TO_APPROACH:
                return [*back, *self._to_start(now_ns)]
            return [*back, *self._switch_continuous(now_ns, True)]
        if self.state == State.SWEEPING and stopped and self._run.came_to_rest(now_ns):
            return self._set(State.SWEEPING, f"{self._where()}: {self._run.phase.value}", log=False)
        if back:
            return back
        if self.state in (State.MEASURING, State.READING) and not stopped:
            # Moving again while the tracker measures: its reading, if any, is not taken.
            self._request += 1
            warning = Log(Level.WARN, f"stop {self.stop + 1}: the robot moved during the measurement; waiting again")
            return [warning, *self._set(State.MOVING, f"{self._where()}: moved again during the measurement")]
        if self.state == State.READING and self._reading_stamp is not None and stamp_ns > self._reply_ns:
            # Still on both sides of the reading: only now is it known that the robot stood still. Judged by
            # the reply's arrival, not the reading's stamp: that is on the tracker's clock, never the robot's.
            self._still_after_reading = True
            return self._tie(now_ns)
        return []

    def measure_reply(self, now_ns: int, request: int, reading_stamp_ns: int | None, reason: str) -> list[Action]:
        """The tracker's answer to `request`: the stamp of its reading, or None and why there is none."""
        self._advance_clock(now_ns)
        if request != self._request or self.state != State.MEASURING:
            return []
        if reading_stamp_ns is None:
            return self._retry(now_ns, reason)
        self._reading_stamp, self._reply_ns = reading_stamp_ns, now_ns
        detail = f"{self._where()}: reading at {reading_stamp_ns} ns"
        return [*self._set(State.READING, detail, log=False), *self._tie(now_ns)]

    def continuous_reply(self, now_ns: int, request: int, success: bool, message: str) -> list[Action]:
        """The tracker's answer to SwitchContinuous `request`."""
        self._advance_clock(now_ns)
        if request != self._request or self.state != State.SWEEPING:
            return []
        run = self._run
        if run.phase == Phase.STREAM_ON:
            if not success:
                return self._set(State.PAUSED, f"{self._where()}: the tracker's continuous mode did not switch on: "
                                 f"{message}; resume to try again", Level.ERROR)  # fmt: skip
            assert self.robot is not None
            points = sweep_trajectory(run.sweep, self.robot.joints[run.sweep.joint - 1])
            run.switched_on(now_ns, points)
            return [self._event(Event.START, run.start_ns), CommandSweep(points, run.start_ns),
                    *self._set(State.SWEEPING, f"{self._where()}: {run.phase.value}", log=False)]  # fmt: skip
        if run.phase != Phase.STREAM_OFF:
            return []
        out: list[Action] = []
        if not success:
            out.append(Log(Level.WARN, f"{self._where()}: the tracker's continuous mode did not switch off: {message}"))
        run.switched_off(now_ns)
        return [*out, *self._set(State.SWEEPING, f"{self._where()}: {run.phase.value}", log=False),
                *self._judge(now_ns)]  # fmt: skip

    def stream_batch(self, now_ns: int, stamps_ns: np.ndarray) -> list[Action]:
        """A batch of the tracker's stream: its readings' stamps (the tracker's clock)."""
        self._advance_clock(now_ns)
        if self.state != State.SWEEPING or self._run.phase == Phase.TO_START:
            return []
        self._run.watch.batch(now_ns, stamps_ns)
        return self._judge(now_ns) if self._run.phase == Phase.CHECKING else []

    def _judge(self, now_ns: int) -> list[Action]:
        """The run just streamed: the sweep swept, or swept again, or the campaign ended without it."""
        run = self._run
        verdict = run.verdict(now_ns)
        if verdict is None:
            return []
        where = self._where()
        if verdict:
            run.failed_runs += 1
            self.lost_readings += 1
            out: list[Action] = [self._event(Event.END, run.end_ns, complete=False)]
            tries = self.timing.max_retries + 1
            if run.failed_runs >= tries:
                detail = (
                    f"{where}: not streamed whole in {tries} runs (the last: {verdict}): the campaign ends without it"
                )
                return [*out, *self._set(State.ABORTED, detail, Level.ERROR)]
            warning = Log(Level.WARN, f"{where}: {verdict}; sweeping it again (run {run.failed_runs + 1} of {tries})")
            return [*out, warning, *self._command_or_finish(now_ns)]
        swept = SweptRun(self.swept + 1, run.start_ns, run.end_ns)
        # Saved before its end is published: a restart then sweeps it again only if the file does not hold it.
        if self._save_progress is not None:
            try:
                self._save_progress(self.done, [*self.swept_runs, swept])
            except ProgressFileError as error:
                return self._set(State.PAUSED, f"{where}: not kept: {error}", Level.ERROR)
        out = [self._event(Event.END, run.end_ns)]
        self.swept_runs.append(swept)
        self._cycle = None
        self._clock.finished()
        return [*out, Log(Level.OK, f"{where} swept"), *self._command_or_finish(now_ns)]

    def reading(self, now_ns: int, stamp_ns: int) -> list[Action]:
        """A reading on the tracker's topic (it may come before the measure reply)."""
        self._advance_clock(now_ns)
        self._readings[stamp_ns] = None
        while len(self._readings) > _RECENT_READINGS:
            self._readings.popitem(last=False)
        return self._tie(now_ns)

    # --- transitions ----------------------------------------------------------------------
    def _advance_clock(self, now_ns: int) -> None:
        self._clock.advance(now_ns, self.state in _RUNNING)

    def _publish_status(self, now_ns: int) -> SequencerStatus:
        self._status_ns = now_ns
        return self.status()

    def _set(self, state: State, detail: str, level: Level = Level.OK, log: bool = True) -> list[Action]:
        """A change of state (or of what it is waiting for): one status, and the line in the log."""
        self.state, self.detail, self.level = state, detail, level
        out: list[Action] = [Log(level, detail)] if log else []
        return [*out, self._publish_status(self._clock.now_ns or 0)]

    def _resume(self) -> list[Action]:
        self._tracker_lost = False
        self._request += 1
        return self._set(State.WAITING, f"resumed: {self._where()} next")

    def _command_or_finish(self, now_ns: int) -> list[Action]:
        if self.stop < len(self.plan):
            return self._command(now_ns, self.plan.q[self.stop], self._where())
        if self.swept < len(self.plan.continuous):
            assert self.robot is not None
            self._cycle = self._cycle or SweepCycle(self._sweep())
            self._cycle.to_approach()
            return self._command(now_ns, approach_pose(self._sweep(), self.robot),
                                 f"{self._where()}: {self._cycle.phase.value}")  # fmt: skip
        swept = f", {self.swept} continuous sweeps swept" if self.plan.continuous else ""
        return self._set(State.DONE, f"campaign complete: {len(self.plan)} stops measured{swept}")

    def _to_start(self, now_ns: int) -> list[Action]:
        assert self.robot is not None
        run = self._run
        out = self._command(now_ns, start_pose(run.sweep, self.robot.joints[run.sweep.joint - 1]),
                            f"{self._where()}: {Phase.TO_START.value}")  # fmt: skip
        run.to_start()
        return out

    def _command(self, now_ns: int, goal: np.ndarray, where: str) -> list[Action]:
        self._goal = tuple(float(v) for v in goal)
        self._command_ns = now_ns
        self._clock.started()
        self._tries = 0
        self._unfollowed = False
        if self._position is not None and len(self._position) == len(goal):
            self._approach.commanded(self._position, np.asarray(goal, dtype=float), self.detector.position_tolerance)
        self.detector.reset(np.asarray(goal), now_ns)
        return [*self._send_command(now_ns), *self._set(State.MOVING, where, log=False)]

    def _send_command(self, now_ns: int) -> list[Action]:
        self._sent_ns = now_ns
        return [CommandPose(self._goal)]

    def _event(self, event: Event, stamp_ns: int, complete: bool = True) -> SweepEvent:
        return SweepEvent(self.campaign_id, self.swept + 1, self._sweep().joint, event, stamp_ns, complete)

    def _switch_continuous(self, now_ns: int, on: bool) -> list[Action]:
        self._run.switch(now_ns, on)
        self._request += 1
        action = SwitchContinuous(on, self._request)
        return [action, *self._set(State.SWEEPING, f"{self._where()}: {self._run.phase.value}", log=False)]

    def _sweep_tick(self, now_ns: int) -> list[Action]:
        """A continuous sweep's timeouts: the tracker's reply to a switch, the robot's sweep."""
        run = self._run
        due = run.due(now_ns, self.timing)
        match due:
            case Due.NOTHING:
                return []
            case Due.JUDGE:
                return self._judge(now_ns)
            case Due.SWITCH_OFF:
                return self._switch_continuous(now_ns, False)
            case Due.SWITCH_AGAIN:
                return self._switch_continuous(now_ns, run.phase == Phase.STREAM_ON)
            case Due.UNANSWERED:
                detail = (
                    f"{self._where()}: the tracker did not answer a switch of its continuous mode; resume to try again"
                )
            case Due.OVERRUN:
                detail = (f"{self._where()}: the robot did not finish the sweep within {run.duration_ns / NS_PER_S:.1f}"
                          " s and the settle timeout; resume to sweep again")  # fmt: skip
            case _:
                assert_never(due)
        return [*self._cut_sweep(now_ns), *self._set(State.PAUSED, detail, Level.ERROR)]

    def _cut_sweep(self, now_ns: int) -> list[Action]:
        """A sweep stopped short (paused, aborted, timed out): the stream off, its end published as incomplete."""
        if self.state != State.SWEEPING:
            return []
        self._request += 1
        out: list[Action] = [SwitchContinuous(False, self._request)]
        if self._run.began:
            out.append(self._event(Event.END, now_ns, complete=False))
        return out

    def _measure(self, now_ns: int) -> list[Action]:
        self._tries += 1
        self._request += 1
        self._request_ns = now_ns
        self._reading_stamp = None
        self._still_after_reading = False
        detail = f"{self._where()}: try {self._tries}"
        return [RequestMeasurement(self._request), *self._set(State.MEASURING, detail, log=False)]

    def _retry(self, now_ns: int, why: str) -> list[Action]:
        self.lost_readings += 1
        self._request += 1
        if self._tries > self.timing.max_retries:
            # Paused until the tracker answers again: it is asked every tracker_probe_ns.
            self._tracker_lost = True
            self._probe_ns = now_ns
            detail = f"stop {self.stop + 1}: {why} ({self._tries} tries): paused until the tracker answers again"
            return self._set(State.PAUSED, detail, Level.WARN)
        out: list[Action] = [Log(Level.WARN, f"stop {self.stop + 1}: {why}; measuring again")]
        if self.detector.stopped:
            return out + self._measure(now_ns)
        return out + self._set(State.MOVING, f"{self._where()}: {why}; waiting for the robot to be still", log=False)

    def _tie(self, now_ns: int) -> list[Action]:
        """The pose of the stop, stamped as its reading, once the reading is in and the robot was still after it."""
        stamp = self._reading_stamp
        if self.state != State.READING or stamp is None or stamp not in self._readings or not self._still_after_reading:
            return []
        q, approach = tuple(map(float, self.plan.q[self.stop])), self._approach.sides
        tied = TiedStop(self.stop + 1, int(self.plan.sweep[self.stop]), stamp, q, approach, self._approach.travels)
        # Saved before it is published: a restart then re-sends it rather than measures the stop again.
        if self._save_progress is not None:
            try:
                self._save_progress([*self.done, tied], self.swept_runs)
            except ProgressFileError as error:
                return self._set(State.PAUSED, f"stop {self.stop + 1}: not tied: {error}", Level.ERROR)
        where = self._where()
        self.done.append(tied)
        self._clock.finished()
        out: list[Action] = [TiePose(tied)]
        eta = self.eta_s()
        out.append(Log(Level.OK, f"{where} measured" + (f", ETA {eta:.0f} s" if eta is not None else "")))
        if self._tracker_lost:
            self._tracker_lost = False
            out.append(Log(Level.OK, "the tracker answers again: resumed"))
        return out + self._command_or_finish(now_ns)
