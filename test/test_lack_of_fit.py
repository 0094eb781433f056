"""Lack of fit: the structure a calibration leaves against each joint's value, said and counted in the stds; the
simulated joint errors beyond geometry (transmission error, lost motion) it is tested on."""

from __future__ import annotations

import numpy as np
import pytest
from graph_helpers import ONCE_PLAN

from scara_cpa_ros.config import config_file
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.identification.lack_of_fit import joint_lack_of_fit
from scara_cpa_ros.identification.plausibility import plausibility_warnings
from scara_cpa_ros.identification.uncertainty import position_std
from scara_cpa_ros.sequencing import read_plan
from scara_cpa_ros.sequencing.plan_file import paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign, validation_plan
from scara_cpa_ros.sim.joint_errors import JointError, JointErrors

PLANS = {
    "56 stops": paper_plan,
    "each range swept once": lambda: read_plan(ONCE_PLAN)[0],
    "each range swept twelve times": lambda: read_plan(config_file("paper_continuous_plan.yaml"))[0],
}


def _identified(seed: int, plan_name: str, joint_errors: bool):
    rng = np.random.default_rng(seed)
    truth = defective(paper_truth(), rng)
    errors = JointErrors.drawn(truth.joint_types, np.random.default_rng(1000 + seed)) if joint_errors else None
    plan = PLANS[plan_name]()
    points = simulate_campaign(truth, plan, rng, time_offset_s=3.7e-3, rate_hz=500.0, joint_errors=errors)
    return truth, errors, plan, identify(points, "vector"), rng


@pytest.mark.parametrize("plan_name", PLANS)
def test_a_geometric_arm_is_not_said_to_leave_structure(plan_name):
    """Joint errors off: the model describes the simulated arm. Over seeds 0-9 no joint of any plan was flagged
    (0 of 60; the test runs seeds 0-5): the false-alarm rate is 1 % a joint and fit against the noise, less
    with the gate of the stated uncertainty."""
    flagged = [(seed, f.joint) for seed in range(6) for f in _identified(seed, plan_name, False)[3].lack_of_fit]
    assert flagged == []


@pytest.mark.parametrize("plan_name", PLANS)
def test_an_arm_with_joint_errors_is_said_to_leave_structure_and_its_stds_count_it(plan_name):
    """Transmission errors of orders 1-3 (10-40 urad) and lost motion (60-80 urad wide): the geometric
    calibration leaves them, and says so, naming the joint and the size, and what to do (seed 0; over seeds
    0-9, 20 of the 20 joints were flagged with six sweeps a range, the shipped plan's then, 14 of 20 with one,
    17 of 20 with 56 stops, whose one direction of approach a sweep hides the lost motion in the joints'
    zeros)."""
    truth, errors, plan, result, rng = _identified(0, plan_name, True)
    assert [f.joint for f in result.lack_of_fit] == [1, 2]
    for finding in result.lack_of_fit:
        assert 3e-6 < finding.structure < 60e-6 and finding.at_target_m > finding.stated_u_m
        assert result.std[f"dtheta{finding.joint}"] >= finding.structure  # the zero's std counts it
    warnings = [w for w in plausibility_warnings(result) if "leaves structure" in w]
    assert len(warnings) == 2 and "against joint 1's value" in warnings[0] and "urad RMS" in warnings[0]
    assert "transmission error, lost motion" in warnings[0] and "--joint-errors K" in warnings[0]
    # The widened u covers more of what the model leaves at poses approached from either side (measured over
    # seeds 0-9: 79 % of coordinates within 2u for 56 stops, 48 % for six sweeps of each range, the shipped
    # plan's then, against 51 % and 26 % unwidened: the lost motion hides in the clock offset at one speed,
    # which only two speeds tell apart, issue 28).
    q = validation_plan(plan, 200, rng).q
    lag = np.sign(rng.uniform(-1, 1, q.shape)) * [j.lost_motion for j in errors.joints]
    error = np.abs(result.model.target_in_tracker(q) - truth.target_in_tracker(errors.output(q, lag)))
    inside = float(np.mean(error <= 2 * position_std(result.model, result.covariance, q)))
    assert inside > 0.3


def test_the_paper_s_real_arm_leaves_structure_against_both_joints(paper_points):
    """The paper's 56 stops of a real arm: what its vector calibration leaves against each joint's value is
    beyond the noise its successive stops show, and beyond the uncertainty the fit states (the paper's
    held-out points: 0.021 mm mean, against a stated u of about 0.005 mm)."""
    result = identify(paper_points, "vector")
    assert [f.joint for f in result.lack_of_fit] == [1, 2]
    one, two = result.lack_of_fit
    assert one.structure == pytest.approx(25.4e-6, abs=0.5e-6) and two.structure == pytest.approx(48.0e-6, abs=0.5e-6)
    assert result.std["dtheta1"] == pytest.approx(one.structure)


def test_a_joint_error_s_transmission_is_its_harmonics_and_its_lost_motion_is_taken_up_after_each_reversal():
    error = JointError((1.0, 2.0), (2e-5, 1e-5), (0.0, np.pi / 2), lost_motion=3e-5, take_up=1e-3)
    q = np.array([0.0, np.pi / 2])
    np.testing.assert_allclose(error.transmission(q), [1e-5, 2e-5 - 1e-5], atol=1e-15)
    assert error.after(-3e-5, np.array([1e-3]))[0] == pytest.approx(3e-5 - 6e-5 * np.exp(-1.0))
    assert error.after(-3e-5, np.array([0.1]))[0] == pytest.approx(3e-5)  # taken up: hysteresis, not a step
    assert error.after(2e-5, np.array([0.0]))[0] == 2e-5  # no travel, no change
    errors = JointErrors((error, JointError()))
    lags, last = errors.along(np.array([[0.0, 0.0], [0.1, 0.0], [0.05, 0.0]]), np.zeros(2))
    np.testing.assert_allclose(lags[:, 0], [0.0, 3e-5, -3e-5], atol=1e-12)
    np.testing.assert_allclose(last, [-3e-5, 0.0], atol=1e-12)


def test_a_joint_s_test_reports_the_statistic_against_its_threshold_and_the_bins():
    truth, _, _, result, _ = _identified(3, "56 stops", True)
    points = simulate_campaign(truth, paper_plan(), np.random.default_rng(3))
    finding = joint_lack_of_fit(result.model, points, 1, result.covariance)
    assert finding is not None and finding.bins >= 2 and finding.threshold > 0


@pytest.mark.parametrize("seed", [1, 2])
def test_a_geometric_fit_of_continuous_sweeps_states_a_u_that_covers_what_it_leaves(seed):
    """The two-speed plan on the arm with harmonic-drive errors and the shipped gear ratios' ripple, identified
    without the terms: its u counts the terms as large as a fit with them would make them (the binned test sees
    less of a low-order harmonic than there is). 2u holds 99 and 98 % of the coordinates (seeds 1, 2; over
    seeds 1-10 98-100 %, where the structure alone held 59-100 %), whether the direction of approach is told
    or not, and u stays the size of the errors."""
    from scara_cpa_ros.robot import read_robot, shipped_robot_file

    plan, _ = read_plan(config_file("paper_joint_errors_plan.yaml"))
    rng = np.random.default_rng(seed)
    truth = defective(paper_truth(), rng)
    ratios = read_robot(shipped_robot_file(plan.joint_types)).gear_ratios
    errors = JointErrors.drawn(truth.joint_types, np.random.default_rng(1000 + seed), ratios)
    points = simulate_campaign(truth, plan, rng, time_offset_s=3.7e-3, rate_hz=200.0, joint_errors=errors)
    result = identify(points, "vector")
    assert [f.joint for f in result.lack_of_fit] == [1, 2]
    q = validation_plan(plan, 500, rng).q
    direction = np.sign(rng.uniform(-1, 1, q.shape))
    true = truth.target_in_tracker(errors.output(q, direction * [j.lost_motion for j in errors.joints]))
    error = result.model.target_in_tracker(result.model.approached(q, direction)) - true
    for told in (direction, None):
        u = position_std(result.model, result.covariance, q, direction=told)
        assert np.mean(np.abs(error) <= 2 * u) >= 0.95
        assert np.sqrt(np.mean(u**2)) < 1.5 * np.sqrt(np.mean(error**2))
