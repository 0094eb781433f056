"""The compensator node between a planner and the controller: every point corrected, or nothing forwarded."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_helpers import probe_node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from scara_cpa_ros.cli.main import main
from scara_cpa_ros.config import config_file
from scara_cpa_ros.identification.calibration_file import read_calibration, read_calibration_document, write_calibration
from scara_cpa_ros.model.joint_correction import correct_joints, velocity_map
from scara_cpa_ros.nodes.qos import LATCHED, RELIABLE
from scara_cpa_ros.paper import appendix_a_points
from scara_cpa_ros.robot import read_robot
from scara_cpa_ros.topics import (
    CALIBRATION_RESULT,
    COMPENSATOR_STATUS,
    COMPENSATOR_TRAJECTORY,
    JOINT_STATES,
    joint_trajectory_topic,
)

ROBOT = read_robot(config_file("paper_robot.yaml"))


def _trajectory(q_deg, v=None) -> JointTrajectory:
    trajectory = JointTrajectory(joint_names=["joint2", "joint1"])  # the planner's order, not the robot's
    for k, q in enumerate(np.deg2rad(q_deg), start=1):
        point = JointTrajectoryPoint(positions=[float(q[1]), float(q[0])], time_from_start=Duration(sec=k))
        if v is not None:
            point.velocities = [float(v[1]), float(v[0])]
        trajectory.points.append(point)
    return trajectory


@pytest.fixture
def calibration(tmp_path):
    path = tmp_path / "cal.yaml"
    assert main(["identify", str(appendix_a_points()), "--output", str(path)]) in (0, None)
    return path


@pytest.mark.parametrize("source", ["file", "topic"])
@pytest.mark.timeout(120)
def test_the_compensator_forwards_corrected_trajectories_and_refuses_what_it_cannot_correct(
    source, calibration, domain, graph
):
    parameters = {"calibration": str(calibration)} if source == "file" else {}
    graph.start("compensator", parameters)
    model = read_calibration(calibration)
    with probe_node(domain, "planner") as probe:
        node = probe.node
        forwarded, statuses = [], []
        controller = node.create_subscription(
            JointTrajectory, joint_trajectory_topic("scara_controller"), forwarded.append, RELIABLE
        )
        node.create_subscription(DiagnosticArray, COMPENSATOR_STATUS, lambda m: statuses.extend(m.status), LATCHED)
        planner = node.create_publisher(JointTrajectory, COMPENSATOR_TRAJECTORY, RELIABLE)
        if source == "topic":
            result = node.create_publisher(String, CALIBRATION_RESULT, LATCHED)
            result.publish(String(data=json.dumps(yaml.safe_load(calibration.read_text()))))
        assert probe.spin_until(lambda: any("compensating with" in s.message for s in statuses), 30), statuses
        # Both ends matched (volatile topics): else a trajectory sent or forwarded before then is lost.
        assert probe.spin_until(
            lambda: planner.get_subscription_count() > 0 and controller.get_publisher_count() > 0, 30
        )
        q_deg = np.array([[10.0, -40.0], [30.0, -60.0], [50.0, -90.0]])
        v = np.array([0.1, -0.2])
        planner.publish(_trajectory(q_deg, v))
        assert probe.spin_until(lambda: forwarded, 30)
        # The arm stretched: beyond the identified (shorter) arm's reach. Nothing of it is forwarded.
        planner.publish(_trajectory(np.array([[10.0, -40.0], [30.0, 0.2]])))
        assert probe.spin_until(lambda: statuses[-1].level == DiagnosticStatus.ERROR, 30)
        probe.spin(0.5)
    assert len(forwarded) == 1
    assert statuses[-1].message == (
        "trajectory refused: point 2: out of reach of the identified robot: trajectory not forwarded"
    )
    (out,) = forwarded
    assert list(out.joint_names) == ["joint1", "joint2"]
    q = np.array([p.positions for p in out.points])
    expected = correct_joints(model, ROBOT.nominal_model(), np.deg2rad(q_deg))
    np.testing.assert_allclose(q, expected.q, atol=1e-12)
    M = velocity_map(model, ROBOT.nominal_model(), np.deg2rad(q_deg), expected.q)
    np.testing.assert_allclose([p.velocities for p in out.points], M @ v, atol=1e-12)
    assert [p.time_from_start.sec for p in out.points] == [1, 2, 3]


@pytest.mark.parametrize("rest_keeps_approach", [False, True])
@pytest.mark.timeout(120)
def test_a_point_at_rest_takes_off_no_lost_motion_unless_the_robot_keeps_its_side_at_rest(
    rest_keeps_approach, calibration, domain, graph, tmp_path
):
    """At rest, the side is unknown (the mean of both); told the robot keeps it, the side of the move from
    the robot's last joint state."""
    document = read_calibration_document(calibration)
    lost = {"lm1": 7e-5, "lm2": -3e-5}
    model = document.model.with_joint_errors(0, lost_motion=True).with_parameters(**lost)
    with_lost_motion = tmp_path / "lost_motion.yaml"
    write_calibration(with_lost_motion, dataclasses.replace(document, model=model, covariance=None))
    graph.start("compensator", {"calibration": str(with_lost_motion), "rest_keeps_approach": rest_keeps_approach})
    q_deg = np.array([[30.0, -60.0]])
    with probe_node(domain, "planner") as probe:
        node, forwarded = probe.node, []
        controller = node.create_subscription(
            JointTrajectory, joint_trajectory_topic("scara_controller"), forwarded.append, RELIABLE
        )
        planner = node.create_publisher(JointTrajectory, COMPENSATOR_TRAJECTORY, RELIABLE)
        robot = node.create_publisher(JointState, JOINT_STATES, RELIABLE)
        assert probe.spin_until(
            lambda: planner.get_subscription_count() > 0 and controller.get_publisher_count() > 0, 30
        )
        if rest_keeps_approach:
            assert probe.spin_until(lambda: robot.get_subscription_count() > 0, 30)
        robot.publish(JointState(name=["joint1", "joint2"], position=np.deg2rad([10.0, -40.0]).tolist()))
        probe.spin(0.5)
        planner.publish(_trajectory(q_deg))
        assert probe.spin_until(lambda: forwarded, 30)
    geometric = correct_joints(model, ROBOT.nominal_model(), np.deg2rad(q_deg)).q
    taken_off = [-7e-5, -3e-5] if rest_keeps_approach else [0.0, 0.0]  # joint 1 came up, joint 2 down
    np.testing.assert_allclose(np.array(forwarded[0].points[0].positions) - geometric[0], taken_off, atol=1e-12)
