"""The vector model's analytic Jacobian against central differences of the chain itself."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from scara_cpa_ros.identification.adjustment import TrackerResiduals, vector_free
from scara_cpa_ros.model.jacobian import rotated_point_columns, target_columns
from scara_cpa_ros.model.vector_model import parameter_names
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
