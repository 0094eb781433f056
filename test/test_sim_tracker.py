"""The simulated tracker's decisions, free of ROS, on a clock of the test's."""

from __future__ import annotations

import numpy as np

from scara_cpa_ros.sim.instruments import InstrumentClock, TrackerNoise
from scara_cpa_ros.sim.tracker import SimulatedTracker, TrackerSettings

MS = 1_000_000


def _tracker(reseat_std_m: float = 0.0, beam_breaks: float = 0.0) -> SimulatedTracker:
    settings = TrackerSettings(TrackerNoise(0.0, 0.0, 0.0, reseat_std_m), InstrumentClock(0.002, 0.0, 0.0),
                               beam_breaks, 10 * MS, 1e-3, 500 * MS, 1000.0)  # fmt: skip
    return SimulatedTracker(settings, np.random.default_rng(0), clock_start_ns=0)


def _truth(tracker: SimulatedTracker, from_ns: int, to_ns: int, p: tuple[float, float, float]) -> None:
    stamps = np.arange(from_ns, to_ns + 1, MS, dtype=np.int64)
    tracker.target.add(stamps, np.tile(p, (len(stamps), 1)))


def test_a_measurement_s_reading_comes_once_the_truth_covers_its_middle_stamped_on_the_tracker_s_clock():
    tracker = _tracker()
    _truth(tracker, 0, 100 * MS, (1.0, 0.0, 0.0))
    assert tracker.in_view(100 * MS) and not tracker.in_view(700 * MS)
    stamp = tracker.measured(98 * MS)  # its middle, 103 ms, is not known yet
    assert stamp == 103 * MS + 2 * MS
    assert tracker.readings_due(110 * MS) == []
    _truth(tracker, 101 * MS, 120 * MS, (1.0, 0.0, 0.0))
    (reading,) = tracker.readings_due(120 * MS)
    assert reading.stamp_ns == stamp and np.allclose(reading.p_tracker, [1.0, 0.0, 0.0])
    assert reading.covariance.shape == (3, 3) and (tracker.readings, tracker.lost) == (1, 0)


def test_a_reading_whose_truth_comes_too_late_is_lost():
    tracker = _tracker()
    _truth(tracker, 0, 10 * MS, (1.0, 0.0, 0.0))
    tracker.measured(20 * MS)  # its middle at 25 ms, its end at 30 ms
    assert tracker.readings_due(30 * MS + 500 * MS) == [] and tracker.lost == 0
    assert tracker.readings_due(30 * MS + 500 * MS + 1) == []
    assert (tracker.readings, tracker.lost) == (0, 1)


def test_measuring_the_pose_measured_last_again_re_seats_the_target_and_a_beam_break_is_a_reading_lost():
    tracker = _tracker(reseat_std_m=1e-3)
    _truth(tracker, 0, 200 * MS, (1.0, 0.0, 0.0))
    tracker.measured(0)
    tracker.measured(50 * MS)
    first, again = tracker.readings_due(200 * MS)
    assert np.allclose(first.p_tracker, [1.0, 0.0, 0.0]) and not np.allclose(again.p_tracker, [1.0, 0.0, 0.0])
    broken = _tracker(beam_breaks=1.0)
    assert broken.beam_breaks() and broken.lost == 1
