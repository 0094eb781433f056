"""The identification node's decisions without ROS: readings and poses in any order, the campaign complete,
statuses whose text comes from their values, a recovery of another campaign refused."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from graph_helpers import ONCE_PLAN

from scara_cpa_ros.data.tied_points import TiedPoints
from scara_cpa_ros.identification.collector import (
    BAG_READ_PERIOD_NS,
    SILENCE_NS,
    STREAM_GRACE_NS,
    STREAM_WAIT_LIMIT_NS,
    Collector,
    Identify,
    PublishCalibration,
    ReadBag,
    Recovery,
)
from scara_cpa_ros.identification.status import CalibrationStatus, Phase
from scara_cpa_ros.identification.sweep_stream import SweepStream
from scara_cpa_ros.sequencing import Event, SweepEvent
from scara_cpa_ros.sequencing.plan_file import paper_plan, plan_document, plan_from_document, with_campaign_id
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign
from scara_cpa_ros.status import Answer, Level, Log

PLAN = paper_plan()
PLAN_TEXT = with_campaign_id(yaml.safe_dump(plan_document(PLAN, ("joint1", "joint2"))), "campaign-a")
POINTS = simulate_campaign(defective(paper_truth(), np.random.default_rng(3)), PLAN, np.random.default_rng(4))
STAMPS = [1_000_000_000 * (k + 1) for k in range(len(POINTS))]


def _statuses(actions: list) -> list[CalibrationStatus]:
    return [a for a in actions if isinstance(a, CalibrationStatus)]


def _feed(collector: Collector, count: int, start: int = 0) -> list:
    """`count` tied points, each its reading then its pose, as the tracker and the sequencer publish them."""
    out = []
    for k in range(start, start + count):
        out += collector.reading(k, STAMPS[k], "laser_tracker", POINTS.p_tracker[k])
        out += collector.pose(k, int(POINTS.sweep[k]), STAMPS[k], POINTS.q[k])
    return out


def _run(collector: Collector, actions: list, bag: Recovery | None = None) -> list:
    """The actions, with each Identify carried out as the node does (and each ReadBag, reading `bag`)."""
    out = []
    for action in actions:
        out.append(action)
        if isinstance(action, Identify):
            out += collector.identify()
        if isinstance(action, ReadBag) and bag is not None:
            out += _run(collector, collector.top_up(0, bag), bag)
    return out


def test_readings_and_poses_before_the_plan_are_kept_and_paired_once_it_comes():
    collector = Collector("vector", "live campaign")
    assert _feed(collector, 10) == []
    actions = collector.plan_received(0, PLAN_TEXT)
    assert _statuses(actions)[-1].message == "collecting: 10 of 56 points"
    assert len(collector.tied) == 10


def test_the_campaign_complete_asks_for_one_identification_and_publishes_a_calibration():
    collector = Collector("vector", "live campaign")
    collector.plan_received(0, PLAN_TEXT)
    actions = _feed(collector, len(POINTS))
    assert sum(isinstance(a, Identify) for a in actions) == 1  # asked once, however many events followed
    actions = _run(collector, actions)
    published = [a for a in actions if isinstance(a, PublishCalibration)]
    assert len(published) == 1 and published[0].document.points == 56
    calibrated = _statuses(actions)[-1]
    assert (calibrated.phase, calibrated.level, calibrated.message) == (Phase.CALIBRATED, Level.OK,
                                                                      "calibrated from 56 points")  # fmt: skip
    assert calibrated.values["points"] == "56" and calibrated.values["stops"] == "56"
    assert float(calibrated.values["mean_residual_mm"]) < float(calibrated.values["max_residual_mm"]) < 0.1


def test_a_repeated_status_carries_the_text_of_its_values():
    """An outside client saw `collecting: 13 of 56 points` repeated with `points` 15: the text is made anew."""
    collector = Collector("vector", "live campaign")
    collector.plan_received(0, PLAN_TEXT)
    _feed(collector, 13)
    _feed(collector, 2, start=13)  # within the collecting status's period: no status of its own
    [repeat] = collector.tick(0)
    assert repeat.values["points"] == "15" and repeat.message == "collecting: 15 of 56 points"
    report = repeat.report()
    assert CalibrationStatus.from_report(report) == repeat


def test_a_status_reads_back_through_its_decoder():
    collector = Collector("cpa", "a bag")
    actions = _run(collector, collector.recorded(PLAN, _tied(len(POINTS))))
    for status in _statuses(actions):
        decoded = CalibrationStatus.from_report(status.report())
        assert decoded.report() == status.report()


def _tied(count: int) -> TiedPoints:
    tied = TiedPoints(PLAN.joint_types)
    for k in range(count):
        tied.add_reading(STAMPS[k], "laser_tracker", POINTS.p_tracker[k])
        tied.add_pose(STAMPS[k], int(POINTS.sweep[k]), POINTS.q[k])
    return tied


def test_a_restarted_node_takes_its_campaigns_points_and_refuses_another_campaigns():
    ours = Collector("vector", "live campaign")
    actions = ours.plan_received(0, PLAN_TEXT, Recovery("bag", PLAN_TEXT, _tied(20)))
    assert len(ours.tied) == 20 and "recovered 20 points from bag" in [s.message for s in _statuses(actions)]
    other = Collector("vector", "live campaign")
    elsewhere = PLAN_TEXT.replace("campaign-a", "campaign-b")
    actions = other.plan_received(0, PLAN_TEXT, Recovery("bag", elsewhere, _tied(20)))
    assert len(other.tied) == 0
    warning = next(s for s in _statuses(actions) if s.level == Level.WARN)
    assert "is from another campaign" in warning.message and "campaign campaign-b, not campaign-a" in warning.message


def test_an_unusable_plan_is_an_error_that_repeats_without_filling_the_log():
    collector = Collector("vector", "live campaign")
    actions = collector.plan_received(0, "format: something else")
    [status] = _statuses(actions)
    assert status.level == Level.ERROR and status.message.startswith("the campaign's plan is unusable")
    assert [a.level for a in actions if isinstance(a, Log)] == [Level.ERROR]
    assert collector.tick(0) == [status]  # repeated, not logged again


def test_no_points_no_identification_and_a_bad_point_is_quarantined():
    collector = Collector("vector", "live campaign")
    assert collector.identify_request()[-1] == Answer(False, "no tied points yet: nothing to identify")
    collector.plan_received(0, PLAN_TEXT)
    p = POINTS.p_tracker.copy()
    p[30] += [2e-3, 0.0, 0.0]  # 2 mm off: the fit's outlier test finds it
    for k in range(len(POINTS)):
        collector.reading(k, STAMPS[k], "laser_tracker", p[k])
        collector.pose(k, int(POINTS.sweep[k]), STAMPS[k], POINTS.q[k])
    actions = collector.identify_request()
    assert actions[-1] == Answer(True, "identified")
    document = next(a for a in actions if isinstance(a, PublishCalibration)).document
    assert [q.stamp_ns for q in document.quarantined] == [STAMPS[30]]
    assert any(s.message.startswith("quarantined 1 points:") for s in _statuses(actions))


@pytest.mark.parametrize("problem", ["disk full", None])
def test_the_calibration_is_written_before_it_is_published(problem):
    written = []

    def write(document):
        written.append(document)
        return problem

    collector = Collector("cpa", "a bag", write=write)
    actions = _run(collector, collector.recorded(PLAN, _tied(len(POINTS))))
    assert len(written) == 1
    calibrated = _statuses(actions)[-1]
    if problem:
        assert calibrated.level == Level.WARN and calibrated.message.endswith(f"was not written: {problem}")
    else:
        assert calibrated.level == Level.OK


def test_the_first_joint_state_publishes_the_status_at_once_and_the_next_ones_wait_for_the_tick():
    collector = Collector("vector", "live campaign")
    (first,) = _statuses(collector.joint_state(["joint1", "joint2"], 1, [0.0, 0.0]))
    assert first.counts.joint_states_received == 1
    assert collector.joint_state(["joint1", "joint2"], 2, [0.0, 0.0]) == []
    assert _statuses(collector.tick(3))[-1].counts.joint_states_received == 2


def test_a_continuous_campaign_is_identified_only_once_its_stream_falls_silent():
    """Under load the stream's last batches come after the last sweep's end: the node waits until neither an
    end nor a batch has come for STREAM_GRACE_NS, so that it identifies what its bag holds."""
    text = with_campaign_id(ONCE_PLAN.read_text(), "campaign-c")
    collector = Collector("vector", "live campaign")
    collector.plan_received(0, text)
    for sweep, joint in ((1, 1), (2, 2)):
        collector.sweep_event(10 * sweep, SweepEvent("campaign-c", sweep, joint, Event.START, 10 * sweep).encode())
        collector.sweep_event(
            10 * sweep + 5, SweepEvent("campaign-c", sweep, joint, Event.END, 10 * sweep + 5).encode()
        )
    now = 100
    for _ in range(20):  # a batch every 0.1 s, for 2 s after the last end
        now += 100_000_000
        collector.stream_batch(now, np.array([now]), np.zeros((1, 3)), "laser_tracker")
        collector.joint_state(["joint1", "joint2"], now, [0, 0])
        assert not any(isinstance(a, Identify) for a in collector.after_sweeps(now))  # the node's, after a drain
    quiet = now + STREAM_GRACE_NS
    assert not any(isinstance(a, Identify) for a in collector.tick(quiet - 1))
    assert any(isinstance(a, Identify) for a in collector.tick(quiet))


def test_an_identification_that_fails_is_not_tried_again_on_its_own_until_new_points_come():
    """The node performs each Identify the collector returns: a failure it asked for itself must be one ERROR,
    not one for each drain or tick that follows."""
    text = with_campaign_id(ONCE_PLAN.read_text(), "campaign-c")
    collector = Collector("vector", "live campaign")
    collector.plan_received(0, text)
    for sweep, joint in ((1, 1), (2, 2)):
        for event, stamp in ((Event.START, 10 * sweep), (Event.END, 10 * sweep + 5)):
            collector.sweep_event(stamp, SweepEvent("campaign-c", sweep, joint, event, stamp).encode())
    errors = 0
    now = STREAM_GRACE_NS
    for _ in range(5):  # no reading at all: nothing to identify from
        now += 100_000_000
        for action in [*collector.after_sweeps(now), *collector.tick(now)]:
            if isinstance(action, Identify):
                errors += sum(isinstance(a, Log) and a.level == Level.ERROR for a in collector.identify())
    assert errors == 1
    collector.stream_batch(now, np.array([now]), np.zeros((1, 3)), "laser_tracker")
    assert any(isinstance(a, Identify) for a in collector.tick(now + STREAM_GRACE_NS))


CONTINUOUS_TEXT = with_campaign_id(ONCE_PLAN.read_text(), "campaign-c")
JOINTS = ["joint1", "joint2"]


def _bag(events: list[SweepEvent], last_state_ns: int | None) -> Recovery:
    """What a restarted node reads of its campaign's bag: the sweeps' events, joint states to last_state_ns."""
    plan, names = plan_from_document(yaml.safe_load(CONTINUOUS_TEXT), Path("plan"))
    stream = SweepStream(plan, names, "campaign-c")
    stream.batch(np.array([1]), np.zeros((1, 3)), "laser_tracker")
    for event in events:
        stream.event(event)
    if last_state_ns is not None:
        stream.joint_state(JOINTS, last_state_ns, [0.0, 0.0])
    return Recovery("bag", CONTINUOUS_TEXT, TiedPoints(plan.joint_types), stream=stream)


def _restarted_and_swept() -> tuple[Collector, list[SweepEvent], int]:
    """A node started again after the first sweep: the second swept live, its stream silent since."""
    events = [SweepEvent("campaign-c", s, s, e, 1000 * s + 500 * (e == Event.END)) for s in (1, 2)
              for e in (Event.START, Event.END)]  # fmt: skip
    collector = Collector("vector", "live campaign")
    collector.plan_received(0, CONTINUOUS_TEXT, _bag(events[:2], 1600))
    for event in events[2:]:
        collector.sweep_event(10, event.encode())
    collector.joint_state(JOINTS, 2600, [0.0, 0.0])
    return collector, events, STREAM_GRACE_NS + 10


def test_a_restarted_node_identifies_once_its_bag_holds_every_sweep_to_its_end():
    """What the recorder took last may not be on disk when the stream falls silent: a node that missed part of
    a sweep reads the bag again, at most every BAG_READ_PERIOD_NS, until it holds the last end and a joint
    state past it; only then does it identify."""
    collector, events, now = _restarted_and_swept()
    assert [a for a in collector.tick(now) if isinstance(a, ReadBag | Identify)] == [ReadBag()]
    behind = collector.top_up(now, _bag(events, 2400))  # the last end in, not the joint states to it
    assert not any(isinstance(a, ReadBag | Identify) for a in behind + collector.tick(now + 1))
    now += BAG_READ_PERIOD_NS
    assert [a for a in collector.tick(now) if isinstance(a, ReadBag | Identify)] == [ReadBag()]
    assert not any(isinstance(a, Identify) for a in collector.top_up(now, _bag(events[:3], 2600)))  # no end yet
    now += BAG_READ_PERIOD_NS
    assert any(isinstance(a, ReadBag) for a in collector.tick(now))
    assert any(isinstance(a, Identify) for a in collector.top_up(now, _bag(events, 2600)))


def test_a_restarted_node_whose_bag_never_catches_up_says_so_and_identifies_from_what_it_holds():
    collector, events, now = _restarted_and_swept()
    unreadable = Recovery("bag", problem="bag: no complete record in the file")
    warned = [s.message for s in _statuses(collector.top_up(now, unreadable) + collector.top_up(now, unreadable))]
    assert warned == ["bag could not be read again: bag: no complete record in the file"]  # once, not each read
    late = now + STREAM_WAIT_LIMIT_NS
    actions = collector.top_up(late, _bag(events, 2400))
    assert any(isinstance(a, Identify) for a in actions)
    assert any("did not hold every sweep to its end within 30 s" in s.message for s in _statuses(actions))


def test_a_restarted_node_of_a_stopped_plan_reads_its_bag_once_and_identifies():
    collector = Collector("vector", "live campaign")
    collector.plan_received(0, PLAN_TEXT, Recovery("bag", PLAN_TEXT, _tied(20)))
    actions = _feed(collector, len(POINTS) - 20, start=20)
    assert [a for a in actions if isinstance(a, ReadBag | Identify)] == [ReadBag()]
    assert [a for a in collector.top_up(99, Recovery("bag", PLAN_TEXT, _tied(56))) if isinstance(a, Identify)]


def test_a_campaign_just_begun_recovers_nothing_and_says_nothing_of_it():
    """The bag exists from the recorder's start, with no campaign data in it yet: no WARN (the node reads it
    again before it identifies, as a restarted one does)."""
    collector = Collector("vector", "live campaign")
    actions = collector.plan_received(0, CONTINUOUS_TEXT, Recovery("bag"))
    assert not [s for s in _statuses(actions) if s.level != Level.OK]


def test_a_stated_covariance_is_waited_for_and_its_absence_said_once():
    """Readings that carry a covariance weight the fit: with every point in, a last covariance may still be on
    its way; after COVARIANCE_WAIT_NS the points are identified unweighted, with one WARN."""
    from scara_cpa_ros.identification.collector import COVARIANCE_WAIT_NS

    collector = Collector("vector", "live campaign")
    collector.plan_received(0, PLAN_TEXT)
    for k in range(len(POINTS) - 1):
        collector.covariance(0, STAMPS[k], np.eye(3) * 1e-10)
    actions = _feed(collector, len(POINTS))
    assert not any(isinstance(a, Identify) for a in actions)
    late = collector.tick(COVARIANCE_WAIT_NS + 100)
    warned = [s.message for s in _statuses(late) if s.level == Level.WARN]
    assert warned == ["1 points came without the covariance their tracker states: the fit is unweighted"]
    assert any(isinstance(a, Identify) for a in late)


def test_points_with_every_covariance_stated_are_identified_weighted():
    collector = Collector("vector", "live campaign")
    collector.plan_received(0, PLAN_TEXT)
    for k in range(len(POINTS)):
        assert collector.covariance(0, STAMPS[k], np.diag([1e-10, 2e-10, 1e-10])) == []
    actions = _run(collector, _feed(collector, len(POINTS)))
    assert any(isinstance(a, PublishCalibration) for a in actions)
    assert collector.tied.point_set().covariance is not None


@pytest.mark.parametrize(
    "covariance, problem",
    [(np.ones((2, 2)), "not a symmetric 3 x 3"), (np.diag([1e-10, -1e-10, 1e-10]), "not positive definite"),
     (np.full((3, 3), np.nan), "not a symmetric"), (np.triu(np.ones((3, 3))), "not a symmetric")],
)  # fmt: skip
def test_a_stated_covariance_that_is_no_covariance_is_set_aside(covariance, problem):
    tied = _tied(3)
    assert problem in (tied.add_covariance(STAMPS[0], covariance) or "")
    assert tied.point_set().covariance is None


def test_a_node_given_its_bag_that_hears_nothing_takes_the_plan_and_points_from_it():
    """A restarted participant may be matched and yet hear nothing: after each silence of SILENCE_NS, the bag."""
    collector = Collector("vector", "live campaign", bag_given=True)
    silent = [a for t in range(0, SILENCE_NS, SILENCE_NS // 10) for a in collector.tick(t)]
    assert not [a for a in silent if isinstance(a, ReadBag)]
    assert [a for a in collector.tick(SILENCE_NS) if isinstance(a, ReadBag)] == [ReadBag()]
    finished = Recovery("bag", PLAN_TEXT, _tied(56))  # another campaign's, maybe
    said = [s.message for s in _statuses(collector.top_up(SILENCE_NS, finished))]
    assert said == ["no plan heard in 10 s, and bag is a finished recording: not taken as this campaign's"]
    assert collector.plan is None and not collector.top_up(2 * SILENCE_NS, finished)  # said once
    bag = Recovery("bag", PLAN_TEXT, _tied(56), recording=True)
    actions = _run(collector, collector.top_up(SILENCE_NS, bag), bag)
    said = [s.message for s in _statuses(actions)]
    assert f"no plan heard in {SILENCE_NS / 1e9:g} s: the plan and points taken from bag" in said
    assert [a.document.points for a in actions if isinstance(a, PublishCalibration)] == [56]


def test_a_node_given_its_bag_reads_it_after_each_silence_until_the_stops_are_in():
    collector = Collector("vector", "live campaign", bag_given=True)
    collector.plan_received(0, PLAN_TEXT, Recovery("bag", PLAN_TEXT, _tied(20)))
    _feed(collector, 10, start=20)  # then nothing: the other 26 reached the recorder alone
    reads = [t for t in range(0, 3 * SILENCE_NS + 1, SILENCE_NS // 2) if ReadBag() in collector.tick(t)]
    assert reads == [SILENCE_NS, 2 * SILENCE_NS, 3 * SILENCE_NS]
    bag = Recovery("bag", PLAN_TEXT, _tied(56))
    actions = _run(collector, collector.top_up(reads[-1], bag), bag)
    assert [a.document.points for a in actions if isinstance(a, PublishCalibration)] == [56]
    assert ReadBag() not in collector.tick(5 * SILENCE_NS)  # identified: no more reads


def test_a_node_without_its_bag_never_reads_one():
    collector = Collector("vector", "live campaign")
    collector.plan_received(0, PLAN_TEXT)
    assert not [t for t in range(0, 5 * SILENCE_NS, SILENCE_NS // 2) if ReadBag() in collector.tick(t)]
