"""Direct tests of the core's small parts: the standstill rule, the tied-point store, the circle fit,
the method table, the quarantine loop and the marker geometry."""

from __future__ import annotations

import numpy as np
import pytest

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.data.tied_points import UNCLAIMED_HORIZON_NS, TiedPoints
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.geometry import circle_fit, plane_fit
from scara_cpa_ros.identification.identify import METHODS, identify
from scara_cpa_ros.identification.markers import AXIS_ARROW_LENGTH_M, feature_polyline, joint_axes
from scara_cpa_ros.identification.quarantine import identify_robustly
from scara_cpa_ros.sequencing.standstill import StandstillDetector

MS = 1_000_000
R2 = ("revolute", "revolute")


def _detector(dwell_ms: int = 100) -> StandstillDetector:
    detector = StandstillDetector(np.array([2e-3, 1e-3]), np.array([1e-4, 1e-4]), dwell_ms * MS)
    detector.reset(np.array([0.5, -0.2]), 1000 * MS)
    return detector


def test_standstill_needs_the_dwell_without_interruption():
    detector = _detector()
    at_goal, zero = np.array([0.5, -0.2]), np.zeros(2)
    assert not detector.update(1000 * MS, at_goal, zero)
    assert not detector.update(1099 * MS, at_goal, zero)
    assert detector.update(1100 * MS, at_goal, zero) and detector.stopped
    # One fast sample starts the dwell over.
    assert not detector.update(1110 * MS, at_goal, np.array([3e-3, 0.0]))
    assert not detector.update(1150 * MS, at_goal, zero)
    assert detector.update(1250 * MS, at_goal, zero)


def test_standstill_needs_the_goal_and_only_counts_samples_after_the_command():
    detector = _detector()
    zero = np.zeros(2)
    assert not detector.update(999 * MS, np.array([0.5, -0.2]), zero)  # before the command
    off = np.array([0.5 + 2e-4, -0.2])
    assert not detector.update(1000 * MS, off, zero) and not detector.update(1200 * MS, off, zero)
    assert not detector.update(1300 * MS, np.array([0.5]), np.array([0.0]))  # wrong joint count
    assert not StandstillDetector(np.ones(2), np.ones(2), 0).update(0, np.zeros(2), np.zeros(2))  # no goal yet
    zero_dwell = _detector(dwell_ms=0)
    assert zero_dwell.update(1000 * MS, np.array([0.5, -0.2]), zero)


def test_tied_points_pair_by_stamp_in_any_order():
    tied = TiedPoints(R2)
    assert tied.add_pose(20, 1, [0.1, 0.2]) is None
    assert tied.add_reading(10, "laser_tracker", (1.0, 2.0, 3.0)) is None
    assert tied.add_reading(20, "laser_tracker", (4.0, 5.0, 6.0)) is None
    assert tied.add_pose(10, 2, [0.3, 0.4]) is None
    assert len(tied) == 2 and tied.is_paired(10) and tied.is_paired(20)
    points = tied.point_set()
    np.testing.assert_array_equal(points.sweep, [2, 1])  # stamp order
    np.testing.assert_array_equal(points.p_tracker, [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_array_equal(points.rows, [1, 2])
    assert tied.add_reading(30, "laser_tracker", (7.0, 8.0, 9.0)) is None
    assert tied.readings_without_pose == [30]


def test_tied_points_keep_each_stop_s_direction_of_approach_and_a_continuous_reading_s_is_its_travel():
    """The tied pose's velocity is each joint's approach (+1, -1, 0); anything else (an earlier sequencer's
    speeds at the measurement) is not known. A stop beside continuous readings keeps its approach."""
    tied = TiedPoints(R2)
    for stamp, approach in ((10, [1.0, -1.0]), (20, [3e-5, -1e-6]), (30, [])):
        tied.add_reading(stamp, "laser_tracker", (1.0, 2.0, float(stamp)))
        assert tied.add_pose(stamp, 1, [0.1, 0.2], approach) is None
    points = tied.point_set()
    np.testing.assert_array_equal(points.approach, [[1, -1], [0, 0], [0, 0]])
    np.testing.assert_array_equal(points.directions, points.approach)
    np.testing.assert_array_equal(points.select(np.array([True, False, True])).approach, [[1, -1], [0, 0]])
    swept = PointSet.from_arrays([1, 1], [[0.0, 0.2], [0.1, 0.2]], np.zeros((2, 3)), R2, dq=[[-0.5, 0.0], [0.5, 0.0]])
    both = points.joined(swept)
    # The stops' approaches, then each swept reading's travel (its held joint brought from below).
    np.testing.assert_array_equal(both.directions, [[1, -1], [0, 0], [0, 0], [-1, 1], [1, 1]])
    unknown = TiedPoints(R2)
    unknown.add_reading(10, "laser_tracker", (1.0, 2.0, 3.0))
    unknown.add_pose(10, 1, [0.1, 0.2])
    assert unknown.point_set().approach is None and unknown.point_set().directions is None


def test_tied_points_keep_each_stop_s_travel_since_its_last_reversal_and_refuse_one_that_is_no_travel():
    """The tied pose's effort: each joint's travel (rad, NaN not known); a negative or infinite one, or one of
    another length, makes the pose's whole travel not known. Joined with continuous readings, theirs: not known."""
    tied = TiedPoints(R2)
    cases = (([1e-3, np.nan], [1e-3, np.nan]), ([1e-3, -1e-4], [np.nan] * 2), ([np.inf, 0.0], [np.nan] * 2),
             ([1e-3], [np.nan] * 2), ([], [np.nan] * 2))  # fmt: skip
    for stamp, (effort, _) in enumerate(cases, start=1):
        tied.add_reading(stamp, "laser_tracker", (1.0, 2.0, float(stamp)))
        assert tied.add_pose(stamp, 1, [0.1, 0.2], [1.0, -1.0], effort) is None
    points = tied.point_set()
    np.testing.assert_array_equal(points.travel, [expected for _, expected in cases])
    swept = PointSet.from_arrays([1], [[0.0, 0.2]], np.zeros((1, 3)), R2, dq=[[-0.5, 0.0]])
    assert np.isnan(points.joined(swept).travel[-1]).all()
    assert np.array_equal(points.select(np.array([True, False, False, False, False])).travel, [[1e-3, np.nan]],
                          equal_nan=True)  # fmt: skip
    unknown = TiedPoints(R2)
    unknown.add_reading(10, "laser_tracker", (1.0, 2.0, 3.0))
    unknown.add_pose(10, 1, [0.1, 0.2], [1.0, 1.0], [np.nan, np.nan])
    assert unknown.point_set().travel is None


def test_tied_points_set_bad_ones_aside_and_merge_repeats():
    tied = TiedPoints(R2)
    assert tied.add_reading(10, "laser_tracker", (1.0, 2.0, 3.0)) is None
    assert tied.add_reading(10, "laser_tracker", (1.0, 2.0, 3.0)) is None  # the same again: merged
    assert "a second reading stamped 10 ns" in tied.add_reading(10, "laser_tracker", (9.0, 2.0, 3.0))
    assert "in frame 'map'" in tied.add_reading(11, "map", (1.0, 2.0, 3.0))
    assert "non-finite" in tied.add_reading(12, "laser_tracker", (np.nan, 2.0, 3.0))
    assert "has 1 joint values, the robot 2" in tied.add_pose(10, 1, [0.1])
    assert "names sweep 3" in tied.add_pose(10, 3, [0.1, 0.2])
    assert "arrived after a later one" in (tied.add_reading(5, "laser_tracker", (0.0, 0.0, 1.0)) or "")
    assert len(tied.set_aside) == 5
    tied.add_pose(10, 1, [0.1, 0.2])
    tied.add_pose(5, 1, [0.3, 0.2])
    tied.quarantine_stamps([tied.paired_stamps[1]], "a reason")
    assert tied.quarantined == {10: "a reason"} and tied.paired_stamps == [5]


def test_tied_points_forget_readings_no_pose_claims():
    tied = TiedPoints(R2)
    tied.add_pose(0, 1, [0.0, 0.0])
    tied.add_reading(0, "laser_tracker", (1.0, 0.0, 0.0))
    tied.add_reading(1, "laser_tracker", (2.0, 0.0, 0.0))
    tied.add_reading(UNCLAIMED_HORIZON_NS + 2, "laser_tracker", (3.0, 0.0, 0.0))
    assert tied.forgotten == 1 and len(tied) == 1  # the paired one is kept
    assert tied.readings_without_pose == [UNCLAIMED_HORIZON_NS + 2]


def _circle(angles: np.ndarray, noise: float = 0.0, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    centre, radius = np.array([0.3, -0.2, 1.1]), 0.45
    u, v = np.array([1.0, 0.0, 0.0]), np.array([0.0, np.cos(0.01), np.sin(0.01)])
    points = centre + radius * (np.outer(np.cos(angles), u) + np.outer(np.sin(angles), v))
    return points + rng.normal(0.0, noise, points.shape), centre, radius, np.cross(u, v)


@pytest.mark.parametrize(
    ("span_deg", "noise", "centre_tol", "radius_tol", "tilt_tol"),
    [(360, 0.0, 1e-12, 1e-12, 1e-7), (180, 10e-6, 20e-6, 20e-6, 1e-4), (20, 10e-6, 1e-3, 1e-3, 5e-3)],
    ids=["exact", "noisy half turn", "short arc"],
)
def test_circle_fit(span_deg, noise, centre_tol, radius_tol, tilt_tol):
    angles = np.deg2rad(np.linspace(0, span_deg, 13, endpoint=span_deg < 360))
    points, centre, radius, normal = _circle(angles, noise)
    circle = circle_fit(points, plane_fit(points))
    assert np.linalg.norm(circle.centre - centre) < centre_tol
    assert abs(circle.radius - radius) < radius_tol
    assert np.arccos(min(1.0, abs(circle.normal @ normal))) < tilt_tol
    assert np.max(np.abs(circle.radial_deviations)) < 5 * noise + 1e-12
    # A short arc fixes the radius poorly, but every point still lies on the fitted circle.
    assert circle.roundness <= 6 * noise + 1e-12


def test_identify_dispatches_on_its_method_and_refuses_others(paper_points):
    assert METHODS == ("vector", "cpa", "dh1", "dh2")
    assert {identify(paper_points, m).method for m in METHODS} == set(METHODS)
    with pytest.raises(ScaraCpaError, match="unknown model 'neural': choose one of vector, cpa, dh1, dh2"):
        identify(paper_points, "neural")


def test_the_quarantine_loop_sets_aside_what_a_sweep_check_names_and_fits_again(paper_points):
    clean = identify_robustly(paper_points, "cpa")
    assert clean.quarantined == () and clean.failure is None
    moved = paper_points.q.copy()
    moved[5, 1] += np.deg2rad(5.0)
    outcome = identify_robustly(PointSet.from_arrays(paper_points.sweep, moved, paper_points.p_tracker, R2), "cpa")
    assert outcome.failure is None and [s.row for s in outcome.quarantined] == [6]
    expected = "in sweep 1, joint 2 moved by up to 5.000 deg (rows 6)"
    assert outcome.quarantined[0].reason.startswith(expected) and outcome.quarantined[0].residual_m is None
    assert outcome.identification.residuals.overall.count == 55


def test_the_quarantine_loop_gives_up_on_a_sweep_that_cannot_serve(paper_points):
    outcome = identify_robustly(paper_points.select(paper_points.sweep == 1), "vector")
    assert outcome.identification is None and outcome.failure.startswith("no sweep for joint 2")


def test_marker_geometry(paper_points):
    result = identify(paper_points, "cpa")
    ring = feature_polyline(result.sweeps[1])
    circle = result.sweeps[1].circle
    assert len(ring) == 97 and np.allclose(ring[0], ring[-1])
    np.testing.assert_allclose(np.linalg.norm(ring - circle.centre, axis=1), circle.radius, rtol=1e-12)
    np.testing.assert_allclose((ring - circle.centre) @ circle.normal, 0.0, atol=1e-12)
    axes = joint_axes(result.model)
    assert len(axes) == 2
    np.testing.assert_allclose(axes[0].p_tracker, result.model.T_tracker_base.translation, atol=1e-12)
    for axis, sweep in zip(axes, (result.sweeps[1], result.sweeps[2]), strict=True):
        arrow = axis.arrow_tip_tracker - axis.p_tracker
        assert np.linalg.norm(arrow) == pytest.approx(AXIS_ARROW_LENGTH_M)
        # Along the axis (axis 2 as at q1 = 0, its sweep at another q1: the same within its small tilt).
        assert arrow @ sweep.axis_direction / AXIS_ARROW_LENGTH_M == pytest.approx(1.0, abs=1e-6)
