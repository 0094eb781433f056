"""The vector model's analytic Jacobian against central differences of the chain itself, and the chunked
problem the adjustment's solver fits against the whole one."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification import chunked
from scara_cpa_ros.identification.adjustment import adjust, vector_free
from scara_cpa_ros.identification.chunked import ChunkedResiduals, ReducedProblem
from scara_cpa_ros.identification.tracker_residuals import TrackerResiduals
from scara_cpa_ros.model.jacobian import rotated_point_columns, target_columns
from scara_cpa_ros.model.vector_model import parameter_names
from scara_cpa_ros.sequencing import read_plan
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan
from scara_cpa_ros.sim.campaign import defective, four_axis_truth, paper_truth, simulate_campaign

STEP = 1e-6


def _random_poses(n_joints: int, rng: np.random.Generator) -> np.ndarray:
    q = rng.uniform(-2.0, 2.0, (9, n_joints))
    if n_joints == 4:
        q[:, 2] = rng.uniform(0.0, 0.2, 9)  # the quill, m
    return q


@pytest.mark.parametrize("truth", [paper_truth, four_axis_truth])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_chain_jacobian_is_the_derivative_of_the_target(truth, seed):
    rng = np.random.default_rng(seed)
    model = defective(truth(), rng)
    q = _random_poses(model.n_joints, rng)
    columns = dict(target_columns(model, q))
    analytic = np.stack([columns[name] for name in parameter_names(model.joint_types)], axis=2)
    for k, name in enumerate(parameter_names(model.joint_types)):
        up = model.with_parameters(**{name: model.parameters[name] + STEP}).target_in_base(q)
        down = model.with_parameters(**{name: model.parameters[name] - STEP}).target_in_base(q)
        np.testing.assert_allclose(analytic[:, :, k], (up - down) / (2 * STEP), rtol=0, atol=1e-8, err_msg=name)


def test_the_rotation_vector_jacobian_holds_away_from_and_at_zero():
    rng = np.random.default_rng(3)
    p = rng.normal(size=(5, 3))
    for rotvec in (np.array([0.4, -0.3, 1.1]), np.zeros(3), np.array([1e-10, 0.0, 0.0])):
        numeric = np.stack(
            [(Rotation.from_rotvec(rotvec + h).apply(p) - Rotation.from_rotvec(rotvec - h).apply(p)) / (2 * STEP)
             for h in STEP * np.eye(3)]
        )  # fmt: skip
        np.testing.assert_allclose(np.stack(list(rotated_point_columns(rotvec, p))), numeric, rtol=0, atol=1e-8)


@pytest.mark.parametrize(("truth", "plan"), [(paper_truth, paper_plan), (four_axis_truth, four_axis_plan)])
def test_the_adjustment_jacobian_is_the_derivative_of_its_residuals(truth, plan):
    """Model parameters and base components together, at a point away from the start (as the solver sees it)."""
    rng = np.random.default_rng(4)
    model = defective(truth(), rng)
    points = simulate_campaign(model, plan(), rng)
    problem = TrackerResiduals(model, vector_free(model.joint_types), points.q, points.p_tracker)
    residuals, jacobian = problem.residuals, problem.jacobian
    x = problem.start() + rng.normal(0.0, 1e-3, len(problem.names))
    numeric = np.column_stack([(residuals(x + h) - residuals(x - h)) / (2 * STEP) for h in STEP * np.eye(len(x))])
    np.testing.assert_allclose(jacobian(x), numeric, rtol=0, atol=1e-8)


def test_the_lost_motion_and_its_take_up_columns_are_the_derivatives_of_the_residuals():
    """At stops of a reversal test (travels since a reversal told, some not known), lm<k> and take_up<k> with
    the geometry; a take-up gone negative in a step of the solver is taken as its magnitude."""
    rng = np.random.default_rng(5)
    model = defective(paper_truth(), rng).with_joint_errors(1, True, (1, 2)).with_parameters(lm1=3e-5, lm2=-2e-5)
    q = _random_poses(2, rng)
    direction = np.sign(rng.uniform(-1, 1, q.shape))
    travel = rng.uniform(0.0, 5e-3, q.shape)
    travel[::4, 1] = np.nan
    p_tracker = model.target_in_tracker(q)
    names = [*vector_free(model.joint_types), "lm1", "lm2", "take_up1", "take_up2"]
    problem = TrackerResiduals(model, names, q, p_tracker, direction=direction, travel=travel)
    for take_up2 in (1.5e-3, -1.5e-3):
        x = problem.start() + rng.normal(0.0, 1e-6, len(names))
        x[names.index("take_up2")] = take_up2
        numeric = np.column_stack([(problem.residuals(x + h) - problem.residuals(x - h)) / (2 * STEP)
                                   for h in STEP * np.eye(len(x))])  # fmt: skip
        np.testing.assert_allclose(problem.jacobian(x), numeric, rtol=0, atol=1e-8)


def _weighted_campaign(seed: int):
    """A continuous campaign's points, each with a stated covariance of its own (a weighted fit)."""
    rng = np.random.default_rng(seed)
    model = defective(paper_truth(), rng)
    plan, _ = read_plan(config_file("paper_joint_errors_plan.yaml"))
    points = simulate_campaign(model, plan, rng, time_offset_s=3.7e-3, rate_hz=40)
    scale = rng.uniform(0.5, 2.0, len(points)) * 1e-10
    covariance = np.einsum("n,ij->nij", scale, np.eye(3)) + 3e-11 * np.ones((3, 3))
    weighted = PointSet.from_arrays(points.sweep, points.q, points.p_tracker, points.joint_types, dq=points.dq,
                                    covariance=covariance)  # fmt: skip
    return model, weighted, rng


def test_the_reduced_problem_gives_the_solver_the_whole_problems_cost_gradient_and_normal_matrix():
    model, points, rng = _weighted_campaign(5)
    names = vector_free(model.joint_types, continuous=True)
    problem = ChunkedResiduals(model, names, points, 3.7e-3, chunk_points=97)
    x = problem.start() + rng.normal(0.0, 1e-5, len(names))
    r, _ = problem.residuals(x)
    J = problem.jacobian(x)
    reduced = ReducedProblem(problem)
    f, F = reduced.fun(x), reduced.jac(x)
    assert f.shape == (len(names) + 1,)
    np.testing.assert_allclose(f @ f, r @ r, rtol=1e-12)
    np.testing.assert_allclose(F.T @ f, J.T @ r, rtol=1e-8, atol=1e-12 * np.abs(J.T @ r).max())
    np.testing.assert_allclose(F.T @ F, J.T @ J, rtol=1e-8, atol=1e-12 * np.abs(J.T @ J).max())


def test_the_factor_by_qr_is_the_factor_by_the_normal_matrix_and_takes_over_beyond_its_condition(monkeypatch):
    """Both keep the residuals of their pass, weighted and in metres, as the problem gives them."""
    model, points, _ = _weighted_campaign(6)
    names = vector_free(model.joint_types, continuous=True)
    problem = ChunkedResiduals(model, names, points, 3.7e-3, chunk_points=500)
    x = problem.start()
    by_normal = problem.factor(x)
    monkeypatch.setattr(chunked, "GRAM_CONDITION", 1.0)  # every Jacobian beyond it
    by_qr = problem.factor(x)
    fitted, metres = problem.residuals(x)
    assert not np.allclose(fitted, metres)  # weighted
    for factor in (by_normal, by_qr):
        assert factor.residuals is not None
        np.testing.assert_array_equal(factor.residuals[0], fitted)
        np.testing.assert_array_equal(factor.residuals[1], metres)
    np.testing.assert_allclose(by_qr.normal, by_normal.normal, rtol=1e-9, atol=1e-12 * np.abs(by_normal.normal).max())
    np.testing.assert_allclose(np.abs(by_qr.R.T @ by_qr.z), np.abs(by_normal.R.T @ by_normal.z), rtol=1e-8)
    np.testing.assert_allclose(by_qr.rho, by_normal.rho, rtol=1e-6)


def test_an_adjustment_does_not_depend_on_its_chunks(monkeypatch):
    model, points, _ = _weighted_campaign(7)
    free = vector_free(model.joint_types, continuous=True)
    whole = adjust(model, points, free, 3.7e-3)
    monkeypatch.setattr(chunked, "CHUNK_POINTS", 113)
    chunks = adjust(model, points, free, 3.7e-3)
    for name in whole.names:
        assert abs(chunks.std[name] - whole.std[name]) <= 1e-6 * whole.std[name], name
    scale = np.abs(whole.covariance).max()
    np.testing.assert_allclose(chunks.covariance, whole.covariance, rtol=1e-6, atol=1e-9 * scale)
    for name, value in whole.model.parameters.items():
        assert abs(chunks.model.parameters[name] - value) <= 1e-3 * whole.std.get(name, 1.0), name
