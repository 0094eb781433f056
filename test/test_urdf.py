"""The calibrated URDF, read by an independent URDF library (yourdfpy): its forward kinematics is predict's."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
import yourdfpy

from scara_cpa_ros.config import config_file
from scara_cpa_ros.paper import appendix_a_points
from scara_cpa_ros.robot import read_robot


@pytest.mark.parametrize(("kind", "robot_file"), [("paper", "paper_robot.yaml"), ("four-axis", "four_axis_robot.yaml")])
def test_the_urdf_from_tracker_to_target_is_what_predict_gives(kind, robot_file, scara_cpa, tmp_path):
    points, calibration, urdf = tmp_path / "points.csv", tmp_path / "cal.yaml", tmp_path / "robot.urdf"
    assert scara_cpa("simulate", points, "--robot", kind, "--seed", "4").code == 0
    assert scara_cpa("identify", points, "--output", calibration).code == 0
    run = scara_cpa("urdf", calibration, urdf)
    assert run.code == 0, run.err
    robot = read_robot(config_file(robot_file))
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.lower, robot.upper, (40, len(robot.joints)))
    scales = [np.rad2deg(1.0) if j.type == "revolute" else 1e3 for j in robot.joints]
    header = ",".join(f"q{k}_{'deg' if j.type == 'revolute' else 'mm'}" for k, j in enumerate(robot.joints, start=1))
    joints = tmp_path / "joints.csv"
    rows = [",".join(f"{v * s:.12f}" for v, s in zip(row, scales, strict=True)) for row in q]
    joints.write_text(header + "\n" + "".join(row + "\n" for row in rows))
    predicted = scara_cpa("predict", calibration, joints)
    assert predicted.code == 0, predicted.err
    p_mm = np.loadtxt(predicted.out.splitlines()[1:], delimiter=",", usecols=(0, 1, 2))

    model = yourdfpy.URDF.load(str(urdf), load_meshes=False, build_scene_graph=True)
    assert model.base_link == "laser_tracker"
    assert list(model.actuated_joint_names) == list(robot.joint_names)
    for joint in robot.joints:
        limit = model.joint_map[joint.name].limit
        assert (limit.lower, limit.upper, limit.velocity) == (joint.lower, joint.upper, joint.velocity)
    for row, expected in zip(q, p_mm, strict=True):
        model.update_cfg(dict(zip(robot.joint_names, row, strict=True)))
        T_tracker_target = model.get_transform(frame_to="target", frame_from="laser_tracker")
        assert np.linalg.norm(T_tracker_target[:3, 3] * 1e3 - expected) < 1e-5
    # The base frame is the calibration's T_tracker_base.
    T_tracker_base = model.get_transform(frame_to="scara_base", frame_from="laser_tracker")
    document = yaml.safe_load(calibration.read_text())
    np.testing.assert_allclose(T_tracker_base, document["base_in_tracker"], atol=1e-12)


def test_urdf_refuses_a_robot_of_other_joints_and_an_existing_file(scara_cpa, tmp_path):
    calibration, urdf = tmp_path / "cal.yaml", tmp_path / "robot.urdf"
    assert scara_cpa("identify", appendix_a_points(), "--output", calibration).code == 0
    run = scara_cpa("urdf", calibration, urdf, "--robot", config_file("four_axis_robot.yaml"))
    assert run.code == 2 and "the robot four_axis_scara has RRPR joints" in run.err and not urdf.exists()
    urdf.write_text("mine")
    run = scara_cpa("urdf", calibration, urdf)
    assert run.code == 2 and urdf.read_text() == "mine"
