"""ISO 9283: the test positions of a robot, and AP, RP, overshoot and stabilisation time on cases worked
by hand."""

from __future__ import annotations

import numpy as np
import pytest

from scara_cpa_ros.config import config_file
from scara_cpa_ros.robot import read_robot
from scara_cpa_ros.verification import iso_positions, pose_characteristics, stabilisation


def test_accuracy_is_the_barycentre_offset_and_repeatability_the_mean_distance_plus_three_std():
    commanded = np.array([0.3, 0.1, 0.0])
    offsets = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]) * 1e-5
    attained = commanded + np.array([2e-5, 0, 0]) + offsets
    result = pose_characteristics(commanded, attained)
    assert result.ap_m == pytest.approx(2e-5)
    # Every attained position is 1e-5 from the barycentre: mean 1e-5, std 0.
    assert result.rp_m == pytest.approx(1e-5)
    assert result.cycles == 4


def test_repeatability_counts_the_spread_of_the_distances():
    attained = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 3.0]]) * 1e-5  # in the arm's plane
    result = pose_characteristics(np.zeros(2), attained)
    distances = np.linalg.norm(attained - attained.mean(axis=0), axis=1)
    assert result.rp_m == pytest.approx(distances.mean() + 3 * distances.std(ddof=1))
    with pytest.raises(ValueError, match="at least two cycles"):
        pose_characteristics(np.zeros(2), attained[:1])


def test_a_damped_approach_has_its_overshoot_and_stabilisation_time():
    t = np.linspace(0.0, 1.0, 1001)  # 1 kHz
    # From 1 mm away, a damped oscillation about the rest position: 10 Hz, decaying in 0.1 s.
    tau, period = 0.1, 0.1
    x = 1e-3 * np.exp(-t / tau) * np.cos(2 * np.pi * t / period)
    p = np.column_stack([x, np.zeros_like(t), np.zeros_like(t)])
    result = stabilisation(t, p, np.zeros(3), band_m=1e-5)
    # It enters the band first as it crosses the rest position; the swing beyond is the overshoot.
    assert result.overshoot_m == pytest.approx(-x.min())
    # The envelope falls below the band at tau ln(100) = 0.46 s: the last exit is within half a period of it.
    enters, envelope_in = period / 4, tau * np.log(100)
    assert envelope_in - period / 2 - enters < result.time_s < envelope_in - enters
    with pytest.raises(ValueError, match="does not end inside the band"):
        stabilisation(t, p, np.array([1.0, 0.0, 0.0]), band_m=1e-5)


@pytest.mark.parametrize("robot_file", ["paper_robot.yaml", "four_axis_robot.yaml"])
def test_the_test_positions_lie_in_the_largest_reachable_square_or_cube(robot_file):
    robot = read_robot(config_file(robot_file))
    positions = iso_positions(robot)
    assert positions.names == ("P1", "P2", "P3", "P4", "P5")
    # Reached by the nominal robot, within the joint limits.
    np.testing.assert_allclose(robot.nominal_model().target_in_base(positions.q), positions.p_base, atol=1e-9)
    assert not robot.outside_limits(positions.q).any()
    # P2-P5 on the test plane's diagonals, 10 % of a diagonal in from the corners, about P1.
    offsets = positions.p_base[1:] - positions.p_base[0]
    np.testing.assert_allclose(np.abs(offsets[:, :2]), 0.8 * positions.half_size_m, atol=1e-12)
    np.testing.assert_allclose(offsets.sum(axis=0), 0.0, atol=1e-12)
    quill = "prismatic" in robot.joint_types
    assert np.ptp(positions.p_base[:, 2]) == pytest.approx(1.6 * positions.half_size_m if quill else 0.0)
    # Larger than a token square: 180 mm across or more, on arms that reach 600 mm.
    assert positions.half_size_m > 0.09


def _paper_test(cycles: int = 4):
    from scara_cpa_ros.verification.procedure import PoseTest

    return PoseTest(iso_positions(read_robot(config_file("paper_robot.yaml"))), cycles)


def test_the_pose_test_leads_in_at_p5_then_runs_its_cycles_p1_to_p5():
    test = _paper_test(cycles=4)
    assert len(test) == 1 + 5 * 4
    assert [test.stop(k) for k in range(7)] == [(0, 4), (1, 0), (1, 1), (1, 2), (1, 3), (1, 4), (2, 0)]
    plan = test.plan(test.positions.q, ("revolute", "revolute"))
    assert plan.sweep.tolist()[:7] == [5, 1, 2, 3, 4, 5, 1]
    np.testing.assert_array_equal(plan.q[1], test.positions.q[0])
    assert not plan.repeated.any()  # no stop repeats the one before: no target re-seated
    # Stabilisation and overshoot over the first three cycles, as ISO 9283 (6.9) asks.
    assert [test.streamed(k) for k in (0, 15, 16)] == [True, True, False]


def test_the_evaluation_gives_each_pass_its_accuracy_repeatability_and_settling():
    from scara_cpa_ros.verification import Approach, evaluate, summary_table

    test = _paper_test(cycles=3)
    rng = np.random.default_rng(0)
    approaches = []
    t = np.linspace(0.0, 0.5, 501)
    for pass_name, offset in (("nominal", np.array([5e-4, 0.0, 2e-4])), ("compensated", np.zeros(3))):
        for k in range(len(test)):
            commanded = test.positions.p_base[test.stop(k)[1]]
            attained = commanded + offset + rng.normal(0.0, 1e-6, 3)
            # Arrives 1 mm away along x, oscillates and settles about where it stops.
            x = 1e-3 * np.exp(-t / 0.05) * np.cos(2 * np.pi * 12 * t)
            stream = attained + np.column_stack([x, np.zeros_like(t), np.zeros_like(t)])
            approaches.append(Approach(pass_name, k, 0, 1, attained, t, stream))
    evaluated = evaluate(test, approaches, planar=True, band_m=1e-4)
    document = evaluated.encode()
    assert document["standard"] == "ISO 9283:1998" and document["cycles"] == 3 and document["plane"] == "xy"
    assert len(document["approaches"]) == 2 * len(test)
    for entry in document["positions"]:
        before, after = entry["before"], entry["after"]
        assert before["ap_mm"] == pytest.approx(0.5, abs=0.01)  # in the plane: the height offset apart
        assert before["height_error_mm"] == pytest.approx(0.2, abs=0.01)
        assert after["ap_mm"] < 0.01 and after["rp_mm"] < 0.01
        assert before["overshoot_mm"] == pytest.approx(after["overshoot_mm"], rel=1e-6)
        assert 0 < before["stabilization_time_s"] < 0.5 and before["streamed_cycles"] == 3
        assert len(before["attained_base_m"]) == 3  # the lead-in is not a cycle
    table = summary_table(evaluated)
    assert "P3" in table and "before" in table and "0.5" in table


def test_a_stream_batch_reads_back_with_its_stamps():
    from scara_cpa_ros.topics import STREAM_FIELDS, stream_points

    assert STREAM_FIELDS == ("x", "y", "z", "t")
    p = np.array([[1.0, 2.0, 3.0], [1.5, 2.5, 3.5]])
    data = np.column_stack([p, [0.0, 0.001]]).astype("<f8").tobytes()
    stamps, points = stream_points(10**18, data)
    assert stamps.tolist() == [10**18, 10**18 + 1_000_000]
    np.testing.assert_array_equal(points, p)
