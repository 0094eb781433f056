"""Pairing a continuous sweep's stream with the joint states, without ROS: a sweep followed in time as
scara_sim does, a tracker stamping with its own clock."""

from __future__ import annotations

import numpy as np
import pytest

from scara_cpa_ros.identification.sweep_stream import SweepStream
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import ContinuousSweep, Event, Plan, SweepEvent, start_pose, sweep_trajectory
from scara_cpa_ros.sequencing.continuous import LEAD_S
from scara_cpa_ros.sim.campaign import paper_T_tracker_base
from scara_cpa_ros.sim.motion import JointMove, MotionLimits

TYPES = ("revolute", "revolute")
ROBOT = read_robot(shipped_robot_file(TYPES))
SWEEP = ContinuousSweep(1, np.deg2rad([0.0, -30.0]), np.deg2rad(-15.0), np.deg2rad(90.0), np.deg2rad(20.0))
PLAN = Plan(TYPES, np.zeros(0, int), np.zeros((0, 2)), (SWEEP,))
START_NS = 1_000_000_000_000


def _recorded(
    offset_s: float,
    tracker_hz: float = 1000.0,
    stream_from_s: float = -LEAD_S + 0.05,
    stream=None,
    events_last: bool = False,
    lost_batches: tuple[int, ...] = (),
):
    """The stream of one sweep as the graph gives it: joint states at 100 Hz, readings at tracker_hz from
    stream_from_s after the sweep's start, on a clock offset_s ahead, and the events; into `stream` (a new
    SweepStream by default); the events after everything else, or in their place; the batches numbered in
    `lost_batches` (of 10 readings each) never arrive."""
    rng = np.random.default_rng(1)
    model = ROBOT.nominal_model(paper_T_tracker_base())
    start = start_pose(SWEEP, ROBOT.joints[0])
    points = sweep_trajectory(SWEEP, ROBOT.joints[0])
    limits = MotionLimits(ROBOT.velocity, ROBOT.acceleration)
    move = JointMove.follow(0.0, start, np.zeros(2), [(t, q, v) for t, q, v, _ in points], start, start, limits)
    assert not move.stretched
    duration = points[-1][0]
    stream = stream or SweepStream(PLAN, ROBOT.joint_names, "c")
    start = SweepEvent("c", 1, 1, Event.START, START_NS)
    if not events_last:
        stream.event(start)
    for t in np.arange(-LEAD_S, duration + 0.3, 0.01):
        stream.joint_state(ROBOT.joint_names, START_NS + round(t * 1e9), move.state(max(t, 0.0))[0])
    truth_s = np.arange(stream_from_s, duration + 0.25, 1 / tracker_hz)
    p = model.target_in_tracker(move.true_positions(np.maximum(truth_s, 0.0)))
    p = p + rng.normal(0.0, 1e-5, p.shape)
    stamps = START_NS + np.round((truth_s + offset_s) * 1e9).astype(np.int64)
    for chunk in range(0, len(stamps), 10):
        if chunk // 10 in lost_batches:
            continue
        stream.batch(stamps[chunk : chunk + 10], p[chunk : chunk + 10], "laser_tracker")
    stream.event(SweepEvent("c", 1, 1, Event.END, START_NS + round((duration + 0.3) * 1e9)))
    if events_last:
        stream.event(start)
    return stream, move


@pytest.mark.parametrize("offset_s", [0.0037, -0.05, 2.0])
def test_each_reading_is_tied_to_the_joints_at_its_stamp_on_the_robot_s_clock(offset_s):
    stream, move = _recorded(offset_s)
    assert stream.complete
    (paired,), problems = stream.paired()
    assert problems == []
    assert abs(paired.first_offset_s - offset_s) < 2e-3
    assert len(paired.stamps_ns) > 2 * 0.9 * (SWEEP.high - SWEEP.low) / SWEEP.speed * 1000
    # The joints when each reading was taken: at its stamp less the offset, on the robot's clock.
    taken = paired.q - paired.dq * offset_s
    robot_s = (paired.stamps_ns - START_NS) / 1e9 - offset_s
    np.testing.assert_allclose(taken, move.true_positions(robot_s), atol=1e-9)
    assert set(np.sign(paired.dq[:, 0])) == {-1.0, 1.0} and not paired.dq[:, 1].any()
    np.testing.assert_allclose(np.abs(paired.dq[:, 0]), SWEEP.speed, rtol=1e-9)
    # Constant speed only: every tied value within the sweep's range.
    assert np.all((taken[:, 0] >= SWEEP.low) & (taken[:, 0] <= SWEEP.high))


def test_readings_that_come_before_their_sweep_s_start_or_after_its_end_are_tied_by_their_stamps():
    """Under load, or in a replay, the stream's batches come before or after the events that bound them: each
    reading is tied by its stamps, whatever the order (live as from the bag)."""
    (in_order,), _ = _recorded(0.0037)[0].paired()
    (events_last,), problems = _recorded(0.0037, events_last=True)[0].paired()
    assert problems == []
    np.testing.assert_array_equal(events_last.stamps_ns, in_order.stamps_ns)
    np.testing.assert_array_equal(events_last.q, in_order.q)


def test_readings_that_never_arrived_are_said_and_the_sweep_paired_from_the_others():
    """A replay faster than the machine can take, or a node that fell behind, loses batches of the stream: the
    calibration is of fewer readings than the campaign took, and says so (live, it was silent)."""
    (whole,), _ = _recorded(0.0)[0].paired()
    (partial,), problems = _recorded(0.0, lost_batches=(40, 41, 90))[0].paired()
    assert problems == [
        "continuous sweep 1 (joint 1): 30 of its stream's 11280 readings did not arrive (gaps in their stamps, the "
        "longest 0.021 s): paired from those that did; a replay too fast for this machine? replay it slower, or "
        "identify the bag"
    ]
    assert len(partial.stamps_ns) < len(whole.stamps_ns)


def test_a_sweep_not_swept_to_its_end_is_not_paired_and_says_so():
    stream = SweepStream(PLAN, ROBOT.joint_names, "c")
    stream.event(SweepEvent("c", 1, 1, Event.START, START_NS))
    stream.event(SweepEvent("c", 1, 1, Event.END, START_NS + 10**9, complete=False))
    assert not stream.complete
    assert stream.paired() == ([], ["continuous sweep 1 (joint 1): never swept to its end (paused, aborted, or not "
                                    "recorded): not used"])  # fmt: skip


def test_events_of_another_campaign_or_sweep_are_set_aside():
    stream = SweepStream(PLAN, ROBOT.joint_names, "c")
    assert "of campaign d" in stream.event(SweepEvent("d", 1, 1, Event.START, 0))
    assert "not one of the plan's" in stream.event(SweepEvent("c", 2, 1, Event.START, 0))
    assert "not one of the plan's" in stream.event(SweepEvent("c", 1, 2, Event.START, 0))


def test_a_stream_that_starts_with_the_robot_already_moving_is_refused():
    stream, _ = _recorded(0.0, stream_from_s=0.5)
    (problem,) = stream.paired()[1]
    assert "no sweep seen" in problem


def test_an_empty_or_bad_batch_keeps_nothing_and_says_why():
    stream = SweepStream(PLAN, ROBOT.joint_names, "c")
    assert stream.batch(np.zeros(0, dtype=np.int64), np.zeros((0, 3)), "laser_tracker") is None
    assert "frame 'map'" in stream.batch(np.array([START_NS]), np.zeros((1, 3)), "map")
    assert "non-finite" in stream.batch(np.array([START_NS]), np.full((1, 3), np.nan), "laser_tracker")
    assert stream.readings == 0


def test_a_restarted_node_s_stream_merged_with_what_the_bag_held_pairs_as_one_stream_of_it_all():
    whole, _ = _recorded(0.0037)
    (expected,), _ = whole.paired()
    # The bag held the first half of what came (the stream's readings, the joint states, the events) and a
    # restarted node took the rest, and some of the bag's again.
    recorded = SweepStream(PLAN, ROBOT.joint_names, "c")
    live = SweepStream(PLAN, ROBOT.joint_names, "c")
    readings, states = whole._readings.array(), whole._states.array()
    origin = whole._origin_ns
    half, overlap = len(readings) // 2, len(readings) // 2 - 50
    recorded.batch(origin + readings[:half, 0].astype(np.int64), readings[:half, 1:], "laser_tracker")
    live.batch(origin + readings[overlap:, 0].astype(np.int64), readings[overlap:, 1:], "laser_tracker")
    for row in states:
        (recorded if row[0] < readings[half, 0] else live).joint_state(ROBOT.joint_names, origin + int(row[0]), row[1:])
    for event in whole._events:
        (recorded if event.event == Event.START else live).event(event)
    live.merge(recorded)
    assert live.readings == len(readings) and live.complete
    paired, problems = live.paired()
    assert problems == []
    (merged,) = paired
    np.testing.assert_array_equal(merged.stamps_ns, expected.stamps_ns)
    np.testing.assert_allclose(merged.q, expected.q, atol=1e-12)


def test_a_stream_left_on_across_a_restarted_sweep_gives_the_complete_run_its_own_readings():
    """A sequencer killed after its sweep's start (the tracker left streaming, no end published) and started
    again sweeps it anew: one stretch of readings spans both runs, and the complete one keeps its readings."""
    stream = SweepStream(PLAN, ROBOT.joint_names, "c")
    stream.event(SweepEvent("c", 1, 1, Event.START, START_NS - 30 * 10**9))
    model = ROBOT.nominal_model(paper_T_tracker_base())
    at_rest = model.target_in_tracker(start_pose(SWEEP, ROBOT.joints[0])[None, :])[0]
    stamps = START_NS + 3_700_000 + np.arange(-30_300, -250) * 1_000_000
    p = at_rest + np.random.default_rng(2).normal(0.0, 1e-5, (len(stamps), 3))
    for chunk in range(0, len(stamps), 10):
        stream.batch(stamps[chunk : chunk + 10], p[chunk : chunk + 10], "laser_tracker")
    (alone,), _ = _recorded(0.0037)[0].paired()
    paired, problems = _recorded(0.0037, stream=stream)[0].paired()
    assert problems == [] and len(paired) == 1
    np.testing.assert_array_equal(paired[0].stamps_ns, alone.stamps_ns)
