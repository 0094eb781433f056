"""Simulated robots with known defects: accuracy, honest uncertainties, and the models' ranking."""

import numpy as np
import pytest
from graph_helpers import assert_within_std

from scara_cpa_ros.identification.adjustment import express_in_gauge_of
from scara_cpa_ros.identification.identify import METHODS, identify
from scara_cpa_ros.identification.tracker_residuals import BASE_COMPONENTS
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan
from scara_cpa_ros.sim.campaign import defective, four_axis_truth, paper_truth, simulate_campaign, validation_plan
from scara_cpa_ros.sim.instruments import TrackerNoise

SEEDS = range(20)


def _base_offsets(estimate, truth):
    """Base-frame difference in the estimate's own axes: rotation vector (rad), translation (m)."""
    delta = estimate.T_tracker_base.inv() * truth.T_tracker_base
    return np.concatenate([delta.rotation.as_rotvec(), delta.translation])


def _campaign(seed, robot, plan):
    rng = np.random.default_rng(seed)
    truth = defective(robot(), rng)
    points = simulate_campaign(truth, plan, rng)
    check = validation_plan(plan, 300, rng)
    return truth, points, check


def _study(robot, plan):
    errors = {method: [] for method in METHODS}
    z_scores = []
    for seed in SEEDS:
        truth, points, check = _campaign(seed, robot, plan)
        p_true = truth.target_in_tracker(check.q)
        for method in METHODS:
            result = identify(points, method)
            errors[method].append(np.linalg.norm(result.model.target_in_tracker(check.q) - p_true, axis=1))
            if method == "vector":
                true_here = express_in_gauge_of(truth, result.model, check.q)
                offsets = dict(zip(BASE_COMPONENTS, _base_offsets(result.model, true_here), strict=True))
                for name, std in result.std.items():
                    if std:  # free parameters; the gauge's are fixed
                        value = result.model.parameters.get(name, 0.0)
                        true_value = true_here.parameters[name] if name in true_here.parameters else offsets[name]
                        z_scores.append((value - true_value) / std)
    return {m: np.concatenate(e) for m, e in errors.items()}, np.array(z_scores)


@pytest.fixture(scope="module")
def paper_study():
    return _study(paper_truth, paper_plan())


@pytest.fixture(scope="module")
def four_axis_study():
    return _study(four_axis_truth, four_axis_plan())


def _noise_floor_m():
    # 3D RMS of one tracker reading at the robot's distance (about 2.1 m).
    noise, r = TrackerNoise(), 2.1
    return np.sqrt((noise.range_std_m + noise.range_std_per_m * r) ** 2 + 2 * (noise.angle_std_rad * r) ** 2)


@pytest.mark.parametrize("study", ["paper_study", "four_axis_study"])
def test_vector_model_predicts_within_the_noise_floor(study, request):
    errors, _ = request.getfixturevalue(study)
    floor = _noise_floor_m()
    # Fitted from 56+ points, the model's own error at new poses is well below one reading's noise.
    assert errors["vector"].mean() < 0.5 * floor
    assert np.percentile(errors["vector"], 99) < 1.5 * floor


@pytest.mark.parametrize("study", ["paper_study", "four_axis_study"])
def test_reported_standard_deviations_are_honest(study, request):
    _, z = request.getfixturevalue(study)
    within = np.mean(np.abs(z) < 3)
    # Gaussian: 99.7 % within 3 std. The simulated errors are not all Gaussian and isotropic (range
    # and angle noise, re-seated targets), so ask for 95 %, and that std is not wildly pessimistic.
    assert within >= 0.95, f"only {within:.1%} of true values within 3 std"
    assert 0.5 < np.std(z) < 1.5


@pytest.mark.parametrize("study", ["paper_study", "four_axis_study"])
def test_vector_beats_cpa_beats_dh1(study, request):
    errors, _ = request.getfixturevalue(study)
    mean = {m: e.mean() for m, e in errors.items()}
    assert mean["vector"] < mean["cpa"] < mean["dh1"]
    assert mean["vector"] < mean["dh2"]


def test_the_four_axis_scara_is_identified_joint_by_joint():
    truth, points, check = _campaign(7, four_axis_truth, four_axis_plan())
    result = identify(points, "vector")
    true_here = express_in_gauge_of(truth, result.model, check.q)
    names = ("I3", "J3", "I4", "J4", "a4", "dtheta4", "d4", "a2", "dtheta2")
    assert_within_std({n: result.model.parameters[n] for n in names}, result.std, true_here, k=4.0)
    assert set(result.forms) == {1, 2, 3, 4}
    assert result.forms[3].straightness_m is not None and result.forms[3].flatness_m is None
