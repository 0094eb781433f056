"""The simulated tracker's continuous mode without ROS: every reading due comes, late if the simulation is late;
one the tracker can no longer place is counted lost; a beam break stops the run until it is switched again."""

from __future__ import annotations

import numpy as np

from scara_cpa_ros.sim.stream import ContinuousStream
from scara_cpa_ros.sim.target import KEPT_NS, TargetTrack

MS = 1_000_000


def _samples(since_ns: int, until_ns: int) -> tuple[np.ndarray, np.ndarray]:
    """The true target a millisecond apart, moving along x at 1 m/s."""
    stamps = np.arange(since_ns, until_ns + 1, MS)
    return stamps, np.column_stack([stamps * 1e-9, np.zeros(len(stamps)), np.ones(len(stamps))])


def _track(until_ns: int, since_ns: int = 0) -> TargetTrack:
    track = TargetTrack()
    track.add(*_samples(since_ns, until_ns))
    return track


def test_readings_wait_for_a_late_true_target_and_none_is_skipped():
    stream = ContinuousStream(1000.0, 0.0)
    stream.switch(True, 0, np.random.default_rng(1))
    track = _track(100 * MS)
    first = stream.due(300 * MS, track)  # the simulation 200 ms behind
    track.add(*_samples(101 * MS, 300 * MS))
    second = stream.due(300 * MS, track)
    stamps = np.concatenate([first.stamps_ns, second.stamps_ns])
    np.testing.assert_array_equal(stamps, np.arange(0, 301 * MS, MS))
    assert first.lost == second.lost == 0 and not first.broke


def test_readings_older_than_the_true_target_the_tracker_holds_are_counted_lost():
    stream = ContinuousStream(1000.0, 0.0)
    stream.switch(True, 0, np.random.default_rng(1))
    late = KEPT_NS + 500 * MS
    track = _track(late, since_ns=500 * MS)
    due = stream.due(late, track)
    assert due.lost == 500 and due.stamps_ns[0] == 500 * MS and due.stamps_ns[-1] == late


def test_a_beam_break_stops_the_run_until_the_mode_is_switched_off_and_on():
    stream = ContinuousStream(1000.0, 0.99)
    rng = np.random.default_rng(3)
    stream.switch(True, 0, rng)
    track = _track(2_000 * MS)
    due = stream.due(2_000 * MS, track)
    assert due.broke and 0 < len(due.stamps_ns) < 1000 and np.all(np.diff(due.stamps_ns) == MS)
    after = stream.due(2_000 * MS, _track(3_000 * MS))
    assert not len(after.stamps_ns) and not after.broke
    stream.switch(False, 3_000 * MS, rng)
    stream.switch(True, 3_000 * MS, rng)
    assert stream.due(3_000 * MS, _track(3_000 * MS, since_ns=2_000 * MS)).stamps_ns.tolist() == [3_000 * MS]


def test_readings_taken_before_the_mode_was_switched_off_are_published_once_the_true_target_is_known():
    stream = ContinuousStream(1000.0, 0.0)
    rng = np.random.default_rng(1)
    stream.switch(True, 0, rng)
    first = stream.due(200 * MS, _track(100 * MS))
    stream.switch(False, 200 * MS, rng)
    assert stream.active
    rest = stream.due(400 * MS, _track(400 * MS))
    np.testing.assert_array_equal(np.r_[first.stamps_ns, rest.stamps_ns], np.arange(0, 201 * MS, MS))
    assert not stream.active and not len(stream.due(500 * MS, _track(500 * MS)).stamps_ns)
