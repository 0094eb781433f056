"""The drift check without ROS: its poses, and its chi-square test over simulated robots, unchanged and drifted
(the figures of the README's drift table come from benchmarks/drift_benchmark.py, more robots)."""

from __future__ import annotations

import numpy as np
import pytest

from scara_cpa_ros.drift import drift_check, drift_poses
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import Plan, paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign

ROBOT = read_robot(shipped_robot_file(("revolute", "revolute")))
ROBOTS = 100
A2_CHANGE_M = 5e-5
TILT = A2_CHANGE_M / 0.275
"""A change of I2 (axis 2 tilted) that moves the target 0.05 mm at the end of arm 2."""


def _calibrated(seed: int) -> tuple[object, CalibrationDocument, np.random.Generator]:
    rng = np.random.default_rng(1000 + seed)
    truth = defective(paper_truth(), rng)
    return truth, CalibrationDocument.of(identify(simulate_campaign(truth, paper_plan(), rng), "vector"), "sim"), rng


def _check(document: CalibrationDocument, truth, rng: np.random.Generator, q: np.ndarray):
    measured = simulate_campaign(truth, Plan(truth.joint_types, np.ones(len(q), dtype=int), q), rng)
    return drift_check(document, measured.q, measured.p_tracker, "sim")


def test_the_poses_spread_across_the_joint_limits_where_the_prediction_is_sensitive():
    _, document, _ = _calibrated(0)
    q = drift_poses(document, ROBOT, 8)
    assert q.shape == (8, 2)
    assert np.all((q >= ROBOT.lower) & (q <= ROBOT.upper))
    apart = np.abs(q[:, None, :] - q[None, :, :]).max(axis=2) + np.eye(8)
    assert apart.min() >= 0.2
    np.testing.assert_array_equal(q, drift_poses(document, ROBOT, 8))  # the same calibration, the same poses
    with pytest.raises(ScaraCpaError, match="give 1 to 200 poses"):
        drift_poses(document, ROBOT, 0)


@pytest.mark.timeout(300)
def test_over_100_robots_the_check_holds_its_false_alarm_rate_and_finds_a_0_05_mm_change():
    false_alarms = found_a2 = found_tilt = a2_named = 0
    for seed in range(ROBOTS):
        truth, document, rng = _calibrated(seed)
        q = drift_poses(document, ROBOT, 8)
        false_alarms += _check(document, truth, rng, q).changed
        a2 = _check(document, truth.with_parameters(a2=truth.parameters["a2"] + A2_CHANGE_M), rng, q)
        found_a2 += a2.changed
        a2_named += a2.suspects[0].name == "a2"
        found_tilt += _check(document, truth.with_parameters(I2=truth.parameters["I2"] + TILT), rng, q).changed
    assert false_alarms <= 0.02 * ROBOTS, false_alarms
    assert found_a2 >= 0.95 * ROBOTS and found_tilt >= 0.95 * ROBOTS, (found_a2, found_tilt)
    assert a2_named >= 0.8 * ROBOTS, a2_named


def test_a_calibration_without_covariance_cannot_be_checked():
    truth, _, rng = _calibrated(1)
    cpa = CalibrationDocument.of(identify(simulate_campaign(truth, paper_plan(), rng), "cpa"), "sim")
    with pytest.raises(ScaraCpaError, match="without a covariance: a drift check needs"):
        drift_check(cpa, np.zeros((1, 2)), np.zeros((1, 3)), "#1")
