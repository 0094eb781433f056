"""The campaign's state machine without ROS: a fake robot and tracker around it, on a fake clock."""

from __future__ import annotations

import re
from collections.abc import Callable

import numpy as np
import pytest

from scara_cpa_ros import sequencing
from scara_cpa_ros.errors import ProgressFileError, SweepEventError
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.robot.approach import REVERSAL_RAD
from scara_cpa_ros.sequencing import (
    CommandPose,
    CommandSweep,
    ContinuousSweep,
    Event,
    Plan,
    ProgressFile,
    RequestMeasurement,
    Sequencer,
    SequencerStatus,
    StandstillDetector,
    State,
    SweepEvent,
    SwitchContinuous,
    TiePose,
    Timing,
    sweep_plan,
)
from scara_cpa_ros.sequencing.continuous import LEAD_S
from scara_cpa_ros.sequencing.eta import EtaClock
from scara_cpa_ros.sequencing.sweep_cycle import Due, Phase, SweepCycle
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.status import Answer, Level, Log

STEP_NS = 10_000_000
PLAN = sweep_plan(("revolute", "revolute"), np.array([0.0, -0.5]), {1: np.deg2rad([0.0, 10.0, 20.0, 30.0])})
TIMING = Timing(settle_timeout_ns=2_000_000_000, measure_timeout_ns=500_000_000, max_retries=2)


def _sequencer(done=(), save=None, timing=TIMING) -> Sequencer:
    detector = StandstillDetector(np.full(2, 2e-3), np.full(2, 1e-4), 100_000_000)
    return Sequencer(PLAN, detector, timing, done, save)


class FakeCell:
    """The robot and the tracker around a Sequencer, stepping a fake clock 10 ms at a time.

    The robot is at its goal as soon as it is commanded (still unless `shaking`); the tracker
    answers each request at the next step with a reading, or a beam break, or not at all.
    """

    def __init__(self, sequencer: Sequencer, started: bool = True) -> None:
        self.core = sequencer
        self.now = 0
        self.goal: tuple[float, ...] | None = None
        self.requests: list[int] = []
        self.beam_breaks = 0
        self.readings_lost = 0
        self.tracker_silent = False
        self.tracker_ready = True
        self.shaking = False
        self.robot_ready = True
        self.robot_follows = True
        self.actions = []
        self.take(sequencer.startup(0))
        if started:
            self.take(sequencer.start(0))

    def take(self, actions: list) -> list:
        for action in actions:
            if isinstance(action, CommandPose) and self.robot_follows:
                self.goal = action.q
            elif isinstance(action, RequestMeasurement):
                self.requests.append(action.request)
        self.actions += actions
        return actions

    def step(self) -> None:
        self.now += STEP_NS
        core, now = self.core, self.now
        if self.goal is not None:
            speed = np.full(2, 0.05 if self.shaking else 0.0)
            self.take(core.joint_state(now, now, self.goal, speed))
        requests, self.requests = self.requests, []
        for request in requests:
            if self.tracker_silent:
                continue
            if self.beam_breaks:
                self.beam_breaks -= 1
                self.take(core.measure_reply(now, request, None, "beam break: no reading, measure again"))
            elif self.readings_lost:
                self.readings_lost -= 1
                self.take(core.measure_reply(now, request, now, ""))  # measured, but its reading never comes
            else:
                self.take(core.reading(now, now))
                self.take(core.measure_reply(now, request, now, ""))
        self.take(core.tick(now, self.robot_ready, self.tracker_ready))

    def run_until(self, condition: Callable[[], bool], seconds: float = 30.0) -> bool:
        for _ in range(int(seconds * 1e9 / STEP_NS)):
            if condition():
                return True
            self.step()
        return condition()

    def finish(self) -> None:
        """Runs the campaign to its end: every stop is then tied exactly once, in plan order."""
        assert self.run_until(lambda: self.core.state == State.DONE)
        assert [t.tied.stop for t in self.of(TiePose)] == list(range(1, len(PLAN) + 1))

    def of(self, kind: type) -> list:
        return [a for a in self.actions if isinstance(a, kind)]

    def logged(self, text: str) -> bool:
        return any(text in log.text for log in self.of(Log))


def _done(cell: FakeCell) -> bool:
    return cell.core.state == State.DONE


def test_a_campaign_goes_through_every_state_and_ties_every_stop_once():
    cell = FakeCell(_sequencer())
    assert cell.run_until(lambda: _done(cell))
    ties = cell.of(TiePose)
    assert [t.tied.stop for t in ties] == [1, 2, 3, 4]
    np.testing.assert_allclose([t.tied.q for t in ties], PLAN.q)
    assert len({t.tied.stamp_ns for t in ties}) == 4
    states = [s.values["state"] for s in cell.of(SequencerStatus)]
    changes = [s for i, s in enumerate(states) if i == 0 or s != states[i - 1]]
    assert changes == ["waiting"] + ["moving", "measuring", "reading"] * 4 + ["done"]
    assert cell.logged("campaign complete: 4 stops measured")
    assert cell.core.status().values == {
        "state": "done",
        "stop": "4",
        "stops": "4",
        "lost_readings": "0",
        "eta_s": "0.0",
    }


def test_each_tie_carries_each_joint_s_direction_of_approach_and_the_progress_file_keeps_it(tmp_path):
    """A joint a move takes beyond its tolerance came from that side (+1 from below); one the move leaves keeps
    the side of its last move; before any move it is not known (0). Stops of joint 1 up, then down again."""
    down = Plan(PLAN.joint_types, np.ones(6, dtype=int), np.vstack([PLAN.q, [[0.26, -0.49], [0.09, -0.49]]]))
    progress = ProgressFile(tmp_path / "progress.yaml", "plan")
    detector = StandstillDetector(np.full(2, 2e-3), np.full(2, 1e-4), 100_000_000)
    cell = FakeCell(Sequencer(down, detector, TIMING, save_progress=lambda done, _: progress.save("c", done)))
    cell.goal = (0.0, -0.5)  # where the robot is before the first command: stop 1 moves no joint
    assert cell.run_until(lambda: _done(cell))
    approaches = [t.tied.approach for t in cell.of(TiePose)]
    assert approaches == [(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (1.0, 0.0), (-1.0, 1.0), (-1.0, 1.0)]
    assert [s.approach for s in progress.load().done] == approaches
    # A file of an earlier version has none: read as not known.
    (tmp_path / "old.yaml").write_text(
        "plan: plan\ncampaign_id: c\ndone: [{stop: 1, sweep: 1, stamp_ns: 5, q: [0.0, -0.5]}]\n"
    )
    assert ProgressFile(tmp_path / "old.yaml", "plan").load().done[0].approach == ()


def test_each_tie_of_a_reversal_test_carries_each_joint_s_travel_since_its_last_reversal(tmp_path):
    """Joint 1 up by 2 deg, then back in steps: each stop's travel since the reversal (rad), commanded; then up
    again after those steps, a leg too short (0.7 deg) for the lost motion to have stood at its side: not known
    (NaN), as joint 2, which never reversed, and every joint before a move. The progress file keeps them."""
    degrees = np.array([[18.0, -30.0], [20.0, -30.0], [19.98, -30.0], [19.9, -30.0], [19.3, -30.0], [19.5, -30.0]])
    plan = Plan(PLAN.joint_types, np.ones(len(degrees), dtype=int), np.radians(degrees))
    progress = ProgressFile(tmp_path / "progress.yaml", "plan")
    detector = StandstillDetector(np.full(2, 2e-3), np.full(2, 1e-4), 100_000_000)
    cell = FakeCell(Sequencer(plan, detector, TIMING, save_progress=lambda done, _: progress.save("c", done)))
    cell.goal = tuple(np.radians([10.0, -30.0]))
    assert cell.run_until(lambda: _done(cell))
    travels = np.array([t.tied.travel for t in cell.of(TiePose)])
    expected = np.radians([np.nan, np.nan, 0.02, 0.1, 0.7, np.nan])
    np.testing.assert_allclose(travels[:, 0], expected, rtol=1e-9)
    assert np.isnan(travels[:, 1]).all()
    assert [a[0] for a in (t.tied.approach for t in cell.of(TiePose))] == [1.0, 1.0, -1.0, -1.0, -1.0, 1.0]
    np.testing.assert_array_equal([s.travel for s in progress.load().done], travels)


def test_every_status_message_names_its_state():
    cell = FakeCell(_sequencer())
    cell.beam_breaks = 1
    cell.run_until(lambda: cell.core.stop == 2)
    cell.take(cell.core.pause(cell.now))
    cell.run_until(lambda: False, 1.0)
    cell.take(cell.core.resume(cell.now))
    cell.run_until(lambda: _done(cell))
    statuses = cell.of(SequencerStatus)
    assert {s.values["state"] for s in statuses} == {"waiting", "moving", "measuring", "reading", "paused", "done"}
    for status in statuses:
        assert status.message.startswith(status.values["state"] + ": "), status


def test_nothing_is_commanded_before_the_start_and_the_robot():
    cell = FakeCell(_sequencer(), started=False)
    cell.run_until(lambda: False, 1.0)
    assert cell.of(CommandPose) == [] and cell.core.state == State.WAITING
    cell.robot_ready = False
    assert cell.take(cell.core.start(cell.now))[0] == Answer(True, "started")
    assert cell.core.status().message == "waiting: for the robot and the tracker; stop 1 of 4 (sweep 1) next"
    cell.run_until(lambda: False, 1.0)
    assert cell.of(CommandPose) == []
    cell.robot_ready, cell.robot_follows = True, False
    assert cell.run_until(lambda: bool(cell.of(CommandPose)), 1.0)
    # A command that is not followed is sent again (one sent during discovery may be lost).
    cell.run_until(lambda: False, 1.2)
    assert cell.of(CommandPose) == [CommandPose((0.0, -0.5))] * 3 and cell.core.state == State.MOVING


def test_a_beam_break_is_measured_again_and_costs_no_point():
    cell = FakeCell(_sequencer())
    cell.beam_breaks = 2
    assert cell.run_until(lambda: _done(cell))
    assert cell.core.lost_readings == 2 and len(cell.of(TiePose)) == 4
    assert cell.logged("stop 1: beam break: no reading, measure again; measuring again")


def test_a_reading_that_never_arrives_is_measured_again():
    cell = FakeCell(_sequencer())
    cell.readings_lost = 1
    assert cell.run_until(lambda: cell.core.state == State.READING)
    assert cell.run_until(lambda: cell.core.state != State.READING, 1.0)
    assert cell.core.state == State.MEASURING and cell.core.lost_readings == 1
    assert cell.logged("stop 1: the tracker's reading did not arrive; measuring again")
    cell.finish()


def test_a_robot_that_moves_during_the_measurement_is_measured_again():
    cell = FakeCell(_sequencer())
    cell.tracker_silent = True
    assert cell.run_until(lambda: cell.core.state == State.MEASURING)
    stale = cell.of(RequestMeasurement)[-1].request
    cell.shaking = True
    cell.step()
    assert cell.core.state == State.MOVING and cell.logged("the robot moved during the measurement")
    # The answer to the request made before the robot moved is not taken.
    assert cell.core.measure_reply(cell.now, stale, cell.now, "") == []
    cell.shaking, cell.tracker_silent = False, False
    cell.finish()


def test_a_stop_that_does_not_settle_pauses_with_an_error_and_resumes_at_the_same_stop():
    cell = FakeCell(_sequencer())
    assert cell.run_until(lambda: cell.core.stop == 1)
    cell.shaking = True
    assert cell.run_until(lambda: cell.core.state == State.PAUSED, 3.0)
    status = cell.core.status()
    assert status.level == Level.ERROR
    settle = "the robot did not settle within 2 s; nothing measured; resume to try again"
    assert status.message == f"paused: stop 2 of 4 (sweep 1): {settle}"
    cell.shaking = False
    commands = len(cell.of(CommandPose))
    cell.take(cell.core.resume(cell.now))
    assert cell.run_until(lambda: _done(cell))
    assert len(cell.of(CommandPose)) > commands
    assert [t.tied.stop for t in cell.of(TiePose)] == [1, 2, 3, 4]


def test_a_silent_tracker_pauses_the_campaign_until_it_answers_again():
    cell = FakeCell(_sequencer())
    assert cell.run_until(lambda: cell.core.stop == 1)
    cell.tracker_silent = True
    assert cell.run_until(lambda: cell.core.state == State.PAUSED, 5.0)
    cell.tracker_ready = False  # and then gone from the graph
    status = cell.core.status()
    assert status.level == Level.WARN and "paused until the tracker answers again" in status.message
    assert "the tracker did not answer within 0.5 s (3 tries)" in status.message
    cell.run_until(lambda: False, 5.0)
    assert cell.core.state == State.PAUSED  # not asked while it is not there
    cell.tracker_silent, cell.tracker_ready = False, True
    assert cell.run_until(lambda: cell.core.stop == 2, 5.0)
    assert cell.logged("stop 2: asking the tracker again") and cell.logged("the tracker answers again: resumed")
    cell.finish()


def test_pause_and_resume_measure_the_same_stop_and_ignore_the_old_request():
    cell = FakeCell(_sequencer())
    assert cell.run_until(lambda: cell.core.stop == 1)
    cell.tracker_silent = True
    assert cell.run_until(lambda: cell.core.state == State.MEASURING)
    request = cell.of(RequestMeasurement)[-1].request
    assert cell.take(cell.core.pause(cell.now))[0] == Answer(True, "paused")
    assert cell.core.measure_reply(cell.now, request, cell.now, "") == []
    cell.tracker_silent = False
    cell.run_until(lambda: False, 2.0)
    assert cell.core.state == State.PAUSED and cell.core.stop == 1
    assert cell.core.status().message == "paused: stop 2 of 4 (sweep 1): paused by request"
    assert cell.core.status().level == Level.WARN  # as msg_docs says: paused, by request or for the tracker
    cell.take(cell.core.resume(cell.now))
    cell.finish()


def test_abort_ends_the_campaign_for_good():
    cell = FakeCell(_sequencer())
    assert cell.run_until(lambda: cell.core.stop == 2)
    assert cell.take(cell.core.abort(cell.now))[0] == Answer(True, "aborted")
    assert cell.core.status().level == Level.ERROR
    assert cell.core.status().message == "aborted: aborted by request at stop 3 of 4"
    ties = len(cell.of(TiePose))
    cell.run_until(lambda: False, 3.0)
    assert len(cell.of(TiePose)) == ties and cell.core.state == State.ABORTED
    assert cell.core.start(cell.now) == [Answer(False, "the campaign is aborted: start a new sequencer")]
    assert cell.core.abort(cell.now) == [Answer(False, "the campaign is aborted: nothing to abort")]
    assert cell.core.pause(cell.now) == [Answer(False, "the campaign is aborted: nothing to pause")]
    assert cell.core.resume(cell.now) == [Answer(True, "aborted")] and cell.core.state == State.ABORTED


def test_a_restart_resumes_from_the_progress_file(tmp_path):
    progress = ProgressFile(tmp_path / "progress.yaml", "the plan's text")
    assert progress.load() is None

    def save(done, swept):
        progress.save("campaign-1", done, swept)

    first = FakeCell(_sequencer(save=save))
    assert first.run_until(lambda: first.core.stop == 2)
    saved = progress.load()
    assert saved.campaign_id == "campaign-1" and [s.stop for s in saved.done] == [1, 2]
    # repr: a travel not known is NaN, no equal of itself.
    assert repr(saved.done) == repr(tuple(t.tied for t in first.of(TiePose)))
    second = FakeCell(_sequencer(done=saved.done, save=save))
    # The last tie again (it may not have left before the restart), then the next stop.
    assert repr(second.of(TiePose)[0].tied) == repr(saved.done[-1])
    assert second.logged("resuming at stop 3 of 4")
    assert second.run_until(lambda: _done(second))
    assert [t.tied.stop for t in second.of(TiePose)] == [2, 3, 4]
    assert [s.stop for s in progress.load().done] == [1, 2, 3, 4]
    with pytest.raises(ProgressFileError, match="is the progress of another plan: remove it to start over"):
        ProgressFile(tmp_path / "progress.yaml", "another plan").load()
    (tmp_path / "progress.yaml").write_text("done: [1, 2]\n")
    with pytest.raises(ProgressFileError, match="not a sequencer progress file: remove it to start over"):
        progress.load()


def test_a_progress_file_that_cannot_be_written_pauses_before_the_tie():
    def refuse(_done, _swept):
        raise ProgressFileError("progress.yaml: cannot save the progress (No space left on device): free space")

    cell = FakeCell(_sequencer(save=refuse))
    assert cell.run_until(lambda: cell.core.state == State.PAUSED)
    assert cell.of(TiePose) == [] and cell.core.status().level == Level.ERROR
    assert "not tied: progress.yaml: cannot save the progress" in cell.core.status().message


def test_the_eta_clock_counts_running_time_only_and_the_item_under_way():
    clock = EtaClock()
    assert clock.pace_s() is None and clock.eta_s(3) is None
    clock.advance(0, running=False)
    clock.started()
    clock.advance(2 * NS_PER_S, running=True)  # 2 s on the first item
    clock.finished()
    clock.started()
    assert clock.pace_s() == 2.0 and clock.eta_s(3) == 6.0
    clock.advance(3 * NS_PER_S, running=True)  # 1 s into the next
    assert clock.eta_s(3) == 5.0
    clock.advance(60 * NS_PER_S, running=False)  # paused: nothing counts
    assert clock.eta_s(3) == 5.0 and clock.now_ns == 60 * NS_PER_S
    clock.advance(64 * NS_PER_S, running=True)  # longer than the pace: never below 0
    assert clock.eta_s(1) == 0.0
    clock.finished()
    assert clock.pace_s() == 3.5  # 7 s running over two items


def test_the_eta_is_the_remaining_stops_time_and_does_not_grow_while_paused():
    cell = FakeCell(_sequencer())
    assert cell.core.eta_s() is None
    assert cell.run_until(lambda: cell.core.stop == 1)
    per_stop_s = cell.now / 1e9
    assert cell.core.eta_s() == pytest.approx(3 * per_stop_s, abs=0.05)
    eta = cell.core.eta_s()
    cell.run_until(lambda: False, 0.05)
    assert cell.core.eta_s() == pytest.approx(eta - 0.05, abs=1e-9)  # counting down while it works
    cell.take(cell.core.pause(cell.now))
    paused_eta = cell.core.eta_s()
    etas = []
    for _ in range(100):
        cell.step()
        etas.append(cell.core.eta_s())
    assert etas == [paused_eta] * 100
    cell.take(cell.core.resume(cell.now))
    assert cell.run_until(lambda: cell.core.stop == 2)
    # The time spent paused is not a stop's time: the pace is that of the stops themselves.
    assert cell.core.eta_s() == pytest.approx(2 * per_stop_s, rel=0.3)
    assert cell.run_until(lambda: _done(cell))
    assert cell.core.eta_s() == 0.0


def test_a_reading_is_tied_only_once_the_robot_was_still_after_it():
    cell = FakeCell(_sequencer())
    cell.tracker_silent = True
    assert cell.run_until(lambda: cell.core.state == State.MEASURING)
    request = cell.of(RequestMeasurement)[-1].request
    stamp = cell.now + 1
    # The reply before the reading: READING until the reading comes, and a joint state after it.
    cell.take(cell.core.measure_reply(cell.now, request, stamp, ""))
    assert cell.core.state == State.READING and cell.of(TiePose) == []
    cell.take(cell.core.reading(cell.now, stamp))
    assert cell.of(TiePose) == []
    cell.take(cell.core.joint_state(cell.now + 2, stamp + 1, cell.goal, (0.0, 0.0)))
    assert [t.tied.stamp_ns for t in cell.of(TiePose)] == [stamp]
    assert cell.core.state == State.MOVING


@pytest.mark.parametrize("tracker_ahead_s", [2.0, -2.0])
def test_the_robot_still_after_a_reading_is_judged_on_the_robot_s_clock(tracker_ahead_s):
    """The reading's stamp is on the tracker's clock: ahead, the tie would wait for it (and time out);
    behind, a joint state from before the measurement would pass for one after it."""
    cell = FakeCell(_sequencer())
    cell.tracker_silent = True
    assert cell.run_until(lambda: cell.core.state == State.MEASURING)
    request = cell.of(RequestMeasurement)[-1].request
    stamp = cell.now + int(tracker_ahead_s * 1e9)
    replied = cell.now + 5
    cell.take(cell.core.reading(cell.now + 1, stamp))
    cell.take(cell.core.measure_reply(replied, request, stamp, ""))
    cell.take(cell.core.joint_state(replied, replied - 2, cell.goal, (0.0, 0.0)))  # read before the reply came
    assert cell.of(TiePose) == []
    cell.take(cell.core.joint_state(replied + 2, replied + 1, cell.goal, (0.0, 0.0)))
    assert [t.tied.stamp_ns for t in cell.of(TiePose)] == [stamp]


def test_a_robot_gone_silent_is_waited_for_not_timed_out():
    """A driver restarting sends no joint state: the settle timeout starts again once it is back."""
    cell = FakeCell(_sequencer())
    assert cell.run_until(lambda: cell.core.state == State.MOVING)
    goal = cell.goal
    cell.goal, cell.robot_follows = None, False  # silent: no joint state
    for _ in range(int(2 * TIMING.settle_timeout_ns / STEP_NS)):
        cell.step()
    assert cell.core.state == State.MOVING and cell.core.level == Level.WARN
    assert cell.core.detail.endswith("no joint state: waiting for the robot")
    cell.goal, cell.robot_follows = goal, True
    assert cell.run_until(lambda: cell.core.stop == 2)
    assert not any(isinstance(a, Log) and a.level == Level.ERROR for a in cell.actions)


def test_a_robot_deaf_to_its_command_is_warned_of_and_waited_for_not_timed_out():
    """A command sent before the controller has discovered the sequencer never arrives (a recorder's
    subscription made the topic look listened to): it is sent again and waited for with a WARN, not paused
    for a stop that did not settle; the time to settle starts once the robot follows."""
    cell = FakeCell(_sequencer())
    assert cell.run_until(lambda: cell.core.stop == 1)
    cell.robot_follows = False  # at stop 2's pose (commanded with stop 1's tie), deaf to stop 3's command
    for _ in range(int(2 * TIMING.settle_timeout_ns / STEP_NS)):
        cell.step()
    assert cell.core.state == State.MOVING and cell.core.level == Level.WARN
    where = "stop 3 of 4 (sweep 1)"
    assert cell.core.detail == f"{where}: the robot does not follow the command: sending it again, waiting for it"
    cell.robot_follows = True
    assert cell.run_until(lambda: cell.core.stop == 3, 1.0)
    assert cell.logged(f"{where}: the robot follows the command")
    assert not any(isinstance(a, Log) and a.level == Level.ERROR for a in cell.actions)
    cell.finish()


def test_a_robot_moved_away_while_paused_for_the_tracker_is_sent_back_before_the_tracker_is_asked():
    """A driver restarted at its initial pose while the tracker was silent: the stop's pose is commanded
    again, so that the paused campaign can resume (it asks the tracker only of a robot still at the stop)."""
    cell = FakeCell(_sequencer())
    cell.tracker_silent = True
    assert cell.run_until(lambda: cell.core.state == State.PAUSED)
    goal = cell.goal
    cell.goal = (0.5, 0.5)  # restarted elsewhere
    cell.tracker_silent = False
    assert cell.run_until(lambda: cell.core.stop == 1)  # sent back to its pose, then measured there
    assert [t.tied.q for t in cell.of(TiePose)] == [goal]


CONTINUOUS = ContinuousSweep(1, np.array([0.0, -0.5]), np.deg2rad(-10.0), np.deg2rad(20.0), np.deg2rad(40.0))


class FakeSweepCell(FakeCell):
    """A FakeCell whose robot also follows a commanded sweep in time, and whose tracker switches its
    continuous mode at the next step (or never, `stream_silent`) and streams a reading a millisecond while it
    is on, each batch delivered `stream_latency_ns` late."""

    def __init__(self, sequencer: Sequencer) -> None:
        self.sweep: CommandSweep | None = None
        self.switches: list[SwitchContinuous] = []
        self.stream_silent = False
        self.far_end_unseen = False
        """No joint state while the joint is beyond the sweep's `high` (a fast sweep between two states)."""
        self.broken_runs = 0
        """The next runs of the stream in which the beam breaks, 0.5 s after it was switched on."""
        self.gap_runs = 0
        """The next runs of the stream that lose 0.1 s of readings, 0.5 s after it was switched on."""
        self.stream_latency_ns = 0
        self._streaming = False
        self._stream_on_ns = self._stream_next_ns = 0
        self._broken = self._gap = False
        self._in_flight: list[tuple[int, np.ndarray]] = []
        super().__init__(sequencer)

    def _stream(self) -> None:
        """The readings due up to now, and the batches whose latency has passed."""
        if self._streaming:
            stamps = np.arange(self._stream_next_ns, self.now + 1, 1_000_000)
            since = stamps - self._stream_on_ns
            keep = ~(
                (self._broken & (since >= 500_000_000)) | (self._gap & (since >= 500_000_000) & (since < 600_000_000))
            )
            if len(stamps):
                self._stream_next_ns = int(stamps[-1]) + 1_000_000
                self._in_flight.append((self.now + self.stream_latency_ns, stamps[keep]))
        while self._in_flight and self._in_flight[0][0] <= self.now:
            self.take(self.core.stream_batch(self.now, self._in_flight.pop(0)[1]))

    def _switched(self, switch: SwitchContinuous) -> None:
        self._stream()
        self._streaming = switch.on
        if switch.on:
            self._stream_on_ns = self._stream_next_ns = self.now
            self._broken, self._gap = self.broken_runs > 0, self.gap_runs > 0
            self.broken_runs, self.gap_runs = max(0, self.broken_runs - 1), max(0, self.gap_runs - 1)

    def take(self, actions: list) -> list:
        for action in actions:
            if isinstance(action, CommandSweep):
                self.sweep = action
            elif isinstance(action, CommandPose):
                self.sweep = None
            elif isinstance(action, SwitchContinuous):
                self.switches.append(action)
        return super().take(actions)

    def step(self) -> None:
        if self.sweep is not None:
            times = np.array([0.0] + [p[0] for p in self.sweep.points]) + self.sweep.start_ns / 1e9
            q = np.array([self.goal] + [p[1] for p in self.sweep.points])
            t = (self.now + STEP_NS) / 1e9
            position = np.array([np.interp(t, times, q[:, j]) for j in range(2)])
            moving = times[0] < t < times[-1]
            self.goal = tuple(position)
            if not moving and t >= times[-1]:
                self.sweep = None
            if moving:
                self.now += STEP_NS
                self._stream()
                if not (self.far_end_unseen and position[0] >= CONTINUOUS.high):
                    self.take(self.core.joint_state(self.now, self.now, position, np.array([0.5, 0.0])))
                self.take(self.core.tick(self.now, True, True))
                return
        switches, self.switches = self.switches, []
        for switch in switches:
            if not self.stream_silent:
                self._switched(switch)
                self.take(self.core.continuous_reply(self.now, switch.request, True, "continuous mode"))
        super().step()
        self._stream()


def _sweeping_sequencer(timing=TIMING) -> Sequencer:
    plan = Plan(PLAN.joint_types, PLAN.sweep[:1], PLAN.q[:1], (CONTINUOUS,))
    detector = StandstillDetector(np.full(2, 2e-3), np.full(2, 1e-4), 100_000_000)
    return Sequencer(plan, detector, timing, robot=read_robot(shipped_robot_file(PLAN.joint_types)), campaign_id="c1")


def test_a_continuous_sweep_streams_from_its_start_pose_out_and_back_and_publishes_its_start_and_end():
    cell = FakeSweepCell(_sweeping_sequencer())
    assert cell.run_until(lambda: _done(cell))
    assert [t.tied.stop for t in cell.of(TiePose)] == [1]  # the stop first
    robot = read_robot(shipped_robot_file(PLAN.joint_types))
    start = sequencing.start_pose(CONTINUOUS, robot.joints[0])
    assert start[0] < CONTINUOUS.low and start[1] == -0.5
    np.testing.assert_allclose(cell.of(CommandPose)[-1].q, start)
    (sweep,) = cell.of(CommandSweep)
    assert [p[1][0] for p in sweep.points][1:3] == [CONTINUOUS.high, CONTINUOUS.high + CONTINUOUS.low - start[0]]
    events = cell.of(SweepEvent)
    assert [(e.event, e.sweep, e.joint, e.complete, e.campaign_id) for e in events] == [
        (Event.START, 1, 1, True, "c1"), (Event.END, 1, 1, True, "c1")]  # fmt: skip
    assert events[0].stamp_ns == sweep.start_ns
    assert events[1].stamp_ns >= sweep.start_ns + sweep.points[-1][0] * 1e9
    assert [s.on for s in cell.of(SwitchContinuous)] == [True, False]
    assert cell.logged("campaign complete: 1 stops measured, 1 continuous sweeps swept")
    assert cell.core.status().values["stop"] == cell.core.status().values["stops"] == "2"
    assert SweepEvent.decode(events[1].encode(), "test") == events[1]


class OvershootingCell(FakeCell):
    """A robot whose joints, arriving, go past their goal by `overshoot` of their move's side (one joint state),
    then settle on it."""

    def __init__(self, sequencer: Sequencer, overshoot: float) -> None:
        self.overshoot, self.arrived = overshoot, True
        super().__init__(sequencer)

    def take(self, actions: list) -> list:
        if any(isinstance(a, CommandPose) for a in actions):
            self.before, self.arrived = self.goal, False
        return super().take(actions)

    def step(self) -> None:
        if not self.arrived and self.goal is not None and self.before is not None:
            self.arrived, settled = True, self.goal
            side = np.sign(np.subtract(self.goal, self.before))
            self.goal = tuple(np.add(self.goal, side * self.overshoot))
            super().step()
            self.goal = settled
            return
        super().step()


@pytest.mark.parametrize(("overshoot", "side"), [(2e-5, 1.0), (1e-4, 0.0)])
def test_a_joint_its_settling_took_back_beyond_the_reversal_tolerance_has_no_known_side(overshoot, side):
    """Its lost motion partly taken back, by how much no calibration says (robot.approach): 0, not known; a
    return within REVERSAL_RAD keeps the side (joint 1 moves up at every stop but the first)."""
    assert 2e-5 < REVERSAL_RAD < 1e-4
    detector = StandstillDetector(np.full(2, 2e-3), np.full(2, 1e-4), 100_000_000)
    cell = OvershootingCell(Sequencer(PLAN, detector, TIMING), overshoot)
    cell.goal = (0.0, -0.5)
    assert cell.run_until(lambda: _done(cell))
    approaches = [t.tied.approach for t in cell.of(TiePose)]
    assert [a[0] for a in approaches[1:]] == [side] * (len(PLAN) - 1)
    # A move that leaves the joint where it is does not tell its side again.
    held = Plan(PLAN.joint_types, np.array([1, 2]), np.array([[0.3, -0.5], [0.3, -0.3]]))
    cell = OvershootingCell(Sequencer(held, detector, TIMING), overshoot)
    cell.goal = (0.0, -0.5)
    assert cell.run_until(lambda: _done(cell))
    assert [t.tied.approach for t in cell.of(TiePose)] == [(side, 0.0), (side, side)]


def test_each_run_of_a_sweep_approaches_its_start_with_the_held_joints_moved_away_first():
    """So that each run comes to rest afresh in the joints it holds: no two share a rest error."""
    cell = FakeSweepCell(_sweeping_sequencer())
    cell.broken_runs = 1
    assert cell.run_until(lambda: _done(cell))
    robot = read_robot(shipped_robot_file(PLAN.joint_types))
    start = sequencing.start_pose(CONTINUOUS, robot.joints[0])
    approach = start - np.array([0.0, sequencing.APPROACH_RAD])
    moves = [np.asarray(c.q) for c in cell.of(CommandPose)][1:]  # after the stop's
    assert len(moves) == 4 and len(cell.of(CommandSweep)) == 2  # the run whose stream broke, and the next
    for move, expected in zip(moves, [approach, start, approach, start], strict=True):
        np.testing.assert_allclose(move, expected)


def test_a_sweep_ends_even_when_no_joint_state_shows_the_joint_beyond_its_range():
    cell = FakeSweepCell(_sweeping_sequencer())
    cell.far_end_unseen = True
    assert cell.run_until(lambda: _done(cell))
    assert [(e.event, e.complete) for e in cell.of(SweepEvent)] == [(Event.START, True), (Event.END, True)]


def test_a_sweep_paused_midway_is_published_as_incomplete_and_swept_again_on_resume():
    cell = FakeSweepCell(_sweeping_sequencer())
    assert cell.run_until(lambda: cell.sweep is not None and cell.goal[0] > CONTINUOUS.low)
    cell.take(cell.core.pause(cell.now))
    assert cell.of(SweepEvent)[-1].complete is False and cell.of(SwitchContinuous)[-1].on is False
    cell.take(cell.core.resume(cell.now))
    assert cell.run_until(lambda: _done(cell))
    assert [(e.event, e.complete) for e in cell.of(SweepEvent)] == [
        (Event.START, True), (Event.END, False), (Event.START, True), (Event.END, True)]  # fmt: skip


@pytest.mark.parametrize(
    "broken, why", [("broken_runs", "the stream stopped early: its readings span 0.50 s of"),
                    ("gap_runs", "the stream broke: no reading for 0.10 s")]
)  # fmt: skip
def test_a_sweep_whose_stream_broke_or_lost_readings_is_swept_again_with_a_warning(broken, why):
    cell = FakeSweepCell(_sweeping_sequencer())
    setattr(cell, broken, 2)
    assert cell.run_until(lambda: _done(cell))
    assert [(e.event, e.complete) for e in cell.of(SweepEvent)] == [
        (Event.START, True), (Event.END, False)] * 2 + [(Event.START, True), (Event.END, True)]  # fmt: skip
    warnings = [line.text for line in cell.of(Log) if line.level == Level.WARN]
    assert len(warnings) == 2 and "sweeping it again (run 3 of 3)" in warnings[1]
    assert f"continuous sweep 1 of 1 (joint 1): {why}" in warnings[0]


def test_a_sweep_whose_stream_breaks_in_every_run_ends_the_campaign_with_one_error_naming_it():
    cell = FakeSweepCell(_sweeping_sequencer())
    cell.broken_runs = 99
    assert cell.run_until(lambda: cell.core.state == State.ABORTED)
    errors = [line.text for line in cell.of(Log) if line.level == Level.ERROR]
    assert len(errors) == 1 and re.fullmatch(
        r"continuous sweep 1 of 1 \(joint 1\): not streamed whole in 3 runs \(the last: the stream stopped early: "
        r"its readings span 0\.50 s of 2\.\d\d s\): the campaign ends without it",
        errors[0],
    )
    assert len(cell.of(CommandSweep)) == 3 and not any(e.complete for e in cell.of(SweepEvent) if e.event == Event.END)


def test_a_sweep_waits_for_its_stream_s_late_batches_before_it_is_judged():
    cell = FakeSweepCell(_sweeping_sequencer())
    cell.stream_latency_ns = 700_000_000
    assert cell.run_until(lambda: _done(cell))
    assert [(e.event, e.complete) for e in cell.of(SweepEvent)] == [(Event.START, True), (Event.END, True)]
    assert not [line for line in cell.of(Log) if line.level != Level.OK]


def test_a_restarted_sequencer_sweeps_again_only_the_sweeps_its_progress_file_does_not_hold(tmp_path):
    progress = ProgressFile(tmp_path / "progress.yaml", "the plan's text")

    def save(done, swept):
        progress.save("c1", done, swept)

    plan = Plan(PLAN.joint_types, PLAN.sweep[:1], PLAN.q[:1], (CONTINUOUS, CONTINUOUS))
    robot = read_robot(shipped_robot_file(PLAN.joint_types))
    detector = StandstillDetector(np.full(2, 2e-3), np.full(2, 1e-4), 100_000_000)
    first = FakeSweepCell(Sequencer(plan, detector, TIMING, (), save, robot, "c1"))
    assert first.run_until(lambda: first.core.swept == 1)
    saved = progress.load()
    ends = [e for e in first.of(SweepEvent) if e.event == Event.END]
    assert [(r.sweep, r.start_ns, r.end_ns) for r in saved.swept] == [
        (1, first.of(SweepEvent)[0].stamp_ns, ends[0].stamp_ns)
    ]
    second = FakeSweepCell(Sequencer(plan, detector, TIMING, saved.done, save, robot, "c1", saved.swept))
    assert second.logged("resuming at continuous sweep 2 of 2 (joint 1)")
    assert second.run_until(lambda: _done(second))
    assert {e.sweep for e in second.of(SweepEvent)} == {2} and len(progress.load().swept) == 2
    with pytest.raises(ProgressFileError, match="continuous sweeps are not the plan's"):
        Sequencer(plan, detector, TIMING, (), save, robot, "c1", saved.swept)
    (tmp_path / "progress.yaml").write_text(progress.path.read_text().replace("sweep: 1", "sweep: 2"))
    with pytest.raises(ProgressFileError, match="not a sequencer progress file"):
        progress.load()


def test_a_tracker_that_never_switches_its_continuous_mode_pauses_the_campaign():
    cell = FakeSweepCell(_sweeping_sequencer())
    cell.stream_silent = True
    assert cell.run_until(lambda: cell.core.state == State.PAUSED)
    assert cell.core.level == Level.ERROR and "did not answer a switch of its continuous mode" in cell.core.detail
    assert not cell.of(CommandSweep)


@pytest.mark.parametrize(
    "text, problem",
    [("{", "not JSON"), ('{"format": "x"}', "not a scara_cpa_ros/sweep_event"),
     ('{"format": "scara_cpa_ros/sweep_event", "format_version": 1, "campaign_id": "c", "sweep": 1, "joint": 1, '
      '"event": "start", "stamp_ns": -1, "complete": true}', "stamp_ns"),
     ('{"format": "scara_cpa_ros/sweep_event", "format_version": 1, "campaign_id": "c", "sweep": 1, "joint": 1, '
      '"event": "middle", "stamp_ns": 1, "complete": true}', "neither start nor end")],
)  # fmt: skip
def test_a_malformed_sweep_event_is_refused_with_what_is_wrong(text, problem):
    with pytest.raises(SweepEventError, match=problem):
        SweepEvent.decode(text, "test")


def test_a_sweep_cycle_asks_for_each_switch_again_then_gives_up():
    cycle = SweepCycle(CONTINUOUS)
    cycle.to_approach()
    cycle.to_start()
    assert not cycle.began
    cycle.switch(0, on=True)
    assert cycle.phase == Phase.STREAM_ON and cycle.due(TIMING.measure_timeout_ns, TIMING) == Due.NOTHING
    for tries in range(1, TIMING.max_retries + 1):
        now = tries * (TIMING.measure_timeout_ns + 1)
        assert cycle.due(now, TIMING) == Due.SWITCH_AGAIN
        cycle.switch(now, on=True)
    assert cycle.due(10 * NS_PER_S, TIMING) == Due.UNANSWERED
    cycle.to_start()  # the next run asks afresh
    cycle.switch(20 * NS_PER_S, on=True)
    assert cycle.due(20 * NS_PER_S + TIMING.measure_timeout_ns + 1, TIMING) == Due.SWITCH_AGAIN


def test_a_sweep_cycle_ends_its_run_at_rest_past_the_middle_and_judges_its_stream():
    cycle = SweepCycle(CONTINUOUS)
    cycle.to_start()
    cycle.switch(0, on=True)
    points = [(0.5, None, None, None), (4.0, None, None, None)]
    cycle.switched_on(NS_PER_S, points)
    assert cycle.phase == Phase.RUNNING and cycle.began
    assert cycle.start_ns == NS_PER_S + round(LEAD_S * NS_PER_S) and cycle.duration_ns == 4 * NS_PER_S
    middle = (CONTINUOUS.low + CONTINUOUS.high) / 2
    assert not cycle.came_to_rest(2 * NS_PER_S)  # still at the start: not yet out and back
    assert not cycle.passes_middle(np.array([middle - 0.01, -0.5]))
    assert cycle.passes_middle(np.array([middle + 0.01, -0.5]))
    assert not cycle.passes_middle(np.array([middle + 0.02, -0.5]))  # only the first past it
    assert cycle.came_to_rest(6 * NS_PER_S) and cycle.phase == Phase.AT_REST
    assert cycle.due(6 * NS_PER_S + round(LEAD_S * NS_PER_S) - 1, TIMING) == Due.NOTHING
    end = 6 * NS_PER_S + round(LEAD_S * NS_PER_S)
    assert cycle.due(end, TIMING) == Due.SWITCH_OFF and cycle.end_ns == end
    cycle.switch(end, on=False)
    cycle.switched_off(end + 1000)
    assert cycle.due(end + 2000, TIMING) == Due.JUDGE
    assert cycle.verdict(end + 2000) is None  # no batch yet: not known
    stamps = np.arange(cycle.start_ns - round(LEAD_S * NS_PER_S), end, 5_000_000)
    cycle.watch.batch(end + 3000, stamps)
    assert cycle.verdict(end + 3000) == ""


def test_a_sweep_cycle_gives_a_run_up_when_the_robot_overruns_its_trajectory():
    cycle = SweepCycle(CONTINUOUS)
    cycle.switched_on(0, [(2.0, None, None, None)])
    overrun = cycle.start_ns + cycle.duration_ns + TIMING.settle_timeout_ns
    assert cycle.due(overrun, TIMING) == Due.NOTHING
    assert cycle.due(overrun + 1, TIMING) == Due.OVERRUN
