"""The vector model's kinematics: the paper's nominal model, the frames of eq. 8, inverse kinematics."""

import numpy as np
import pytest
from scipy.spatial.transform import RigidTransform

from scara_cpa_ros.errors import ModelError
from scara_cpa_ros.model.inverse_kinematics import inverse_kinematics
from scara_cpa_ros.model.vector_model import (
    PRISMATIC,
    REVOLUTE,
    VectorModel,
    axis_frame,
    joint_types_from_code,
    parameter_names,
)
from scara_cpa_ros.sim.campaign import four_axis_truth, paper_truth


def test_nominal_model_is_the_papers_eq_6():
    a1, a2, d = 0.325, 0.275, 0.01
    model = VectorModel.zero((REVOLUTE, REVOLUTE)).with_parameters(a1=a1, a2=a2, d2=d)
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (50, 2))
    expected = np.column_stack(
        [
            a2 * np.cos(q[:, 0] + q[:, 1]) + a1 * np.cos(q[:, 0]),
            a2 * np.sin(q[:, 0] + q[:, 1]) + a1 * np.sin(q[:, 0]),
            np.full(50, d),
        ]
    )
    np.testing.assert_allclose(model.target_in_base(q), expected, atol=1e-15)


def test_axis_frame_is_eq_8_and_orthonormal():
    I, J = 0.01, -0.02
    frame = axis_frame(I, J)
    np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-15)
    assert np.linalg.det(frame) == pytest.approx(1.0)
    np.testing.assert_allclose(frame[:, 2], [I, J, np.sqrt(1 - I * I - J * J)])
    # x_i is x'_{i-1} projected on the plane normal to z_i: it lies in the plane of x'_{i-1} and z_i.
    assert np.dot(frame[:, 0], np.cross(frame[:, 2], [1.0, 0.0, 0.0])) == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ModelError, match="K > 0"):
        axis_frame(0.8, 0.7)


def test_tilted_axis_moves_the_target_as_the_geometry_says():
    # Axis 2 tilted by J about x1': at q2 = 90 deg the target rises by a2 * sin(tilt) along z1.
    tilt = 1e-3
    model = VectorModel.zero((REVOLUTE, REVOLUTE)).with_parameters(a1=0.3, a2=0.2, J2=np.sin(tilt))
    p = model.target_in_base(np.array([[0.0, np.pi / 2]]))[0]
    assert p[2] == pytest.approx(-0.2 * np.sin(tilt), rel=1e-9)


def test_tracker_frame_and_vectorisation():
    model = paper_truth()
    q = np.random.default_rng(1).uniform(-1, 1, (1000, 2))
    batch = model.target_in_tracker(q)
    single = np.array([model.target_in_tracker(row[None, :])[0] for row in q[:5]])
    np.testing.assert_allclose(batch[:5], single, atol=1e-15)
    assert batch.shape == (1000, 3)


def test_parameter_names_follow_the_paper():
    assert set(parameter_names((REVOLUTE, REVOLUTE))) == {"a1", "a2", "d2", "dtheta1", "dtheta2", "I2", "J2"}
    assert parameter_names(joint_types_from_code("RRPR")) == (
        "a1", "dtheta1", "I2", "J2", "a2", "dtheta2", "I3", "J3", "I4", "J4", "a4", "dtheta4", "d4",
    )  # fmt: skip
    assert joint_types_from_code("rrpr")[2] == PRISMATIC
    with pytest.raises(ModelError, match="start with R"):
        joint_types_from_code("PR")
    with pytest.raises(ModelError, match="letter other than R and P"):
        joint_types_from_code("RX")


def test_model_refuses_wrong_parameters():
    with pytest.raises(ModelError, match="missing d2"):
        VectorModel((REVOLUTE, REVOLUTE), {"a1": 0, "a2": 0, "dtheta1": 0, "dtheta2": 0, "I2": 0, "J2": 0},
                    RigidTransform.identity())  # fmt: skip
    with pytest.raises(ModelError, match="3 columns"):
        paper_truth().target_in_base(np.zeros((2, 3)))


@pytest.mark.parametrize("elbow", [-1, 1])
def test_inverse_kinematics_round_trip_2r(elbow):
    model = paper_truth()
    rng = np.random.default_rng(2)
    q = np.column_stack([rng.uniform(-0.3, 1.5, 200), elbow * rng.uniform(0.2, 2.0, 200)])
    result = inverse_kinematics(model, model.target_in_tracker(q), elbow=elbow)
    assert result.converged.all()
    np.testing.assert_allclose(result.q, q, atol=1e-9)
    assert result.error_m.max() < 1e-9


def test_inverse_kinematics_round_trip_four_axis_with_given_roll():
    model = four_axis_truth()
    rng = np.random.default_rng(3)
    q = np.column_stack(
        [rng.uniform(-0.3, 1.5, 100), -rng.uniform(0.2, 2.0, 100), rng.uniform(0, 0.15, 100), rng.uniform(-3, 3, 100)]
    )
    q_fixed = np.zeros_like(q)
    q_fixed[:, 3] = q[:, 3]
    result = inverse_kinematics(model, model.target_in_tracker(q), q_fixed)
    np.testing.assert_allclose(result.q, q, atol=1e-8)
    assert result.error_m.max() < 1e-9


def test_inverse_kinematics_compensates_the_defects():
    # Joint values from the nominal model miss by the defects; from the identified one they do not.
    truth = paper_truth()
    nominal = truth.with_parameters(I2=0.0, J2=0.0, dtheta1=0.0, dtheta2=0.0, d2=0.0, a1=0.325, a2=0.275)
    goal = truth.target_in_tracker(np.array([[0.5, -1.0]]))
    miss_nominal = np.linalg.norm(truth.target_in_tracker(inverse_kinematics(nominal, goal).q) - goal)
    miss_identified = np.linalg.norm(truth.target_in_tracker(inverse_kinematics(truth, goal).q) - goal)
    assert miss_nominal > 1e-4 and miss_identified < 1e-9


def test_the_reach_of_a_four_axis_arm_depends_on_its_tool_roll():
    from scara_cpa_ros.model.inverse_kinematics import reach_problems

    model = four_axis_truth()
    # Just inside the stretched arm with the tool (50 mm off the roll axis) pointing outwards; with the
    # tool turned inwards (q4 + pi) the same point is out of reach.
    q = np.array([[0.3, 0.0, 0.05, -model.parameters["dtheta4"]]])
    q_fixed = np.zeros_like(q)
    q_fixed[:, 3] = q[:, 3]
    target = model.target_in_tracker(q) * 0.999 + model.T_tracker_base.translation * 0.001  # 0.999 of the way out
    assert reach_problems(model, target, q_fixed) == {}
    turned_in = q_fixed.copy()
    turned_in[:, 3] += np.pi
    assert list(reach_problems(model, target, turned_in)) == [0]
    result = inverse_kinematics(model, target, q_fixed)
    assert result.converged.all() and result.error_m.max() < 1e-9
