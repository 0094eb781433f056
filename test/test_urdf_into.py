"""urdf --into: the calibration put into a URDF (or xacro) of the user's, with meshes and extra links."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import yourdfpy

from scara_cpa_ros.identification.calibration_file import read_calibration
from scara_cpa_ros.paper import appendix_a_points

LINK = """  <link name="{name}">
    <visual><origin xyz="0.1 0 0.02" rpy="0 0 0"/><geometry><mesh filename="package://my_scara/meshes/{name}.stl"
      scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>
    <collision><origin xyz="0.1 0 0.02" rpy="0 0 0"/><geometry><box size="0.3 0.08 0.05"/></geometry></collision>
    <inertial><mass value="{mass}"/><origin xyz="0.12 0 0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
"""
USER_URDF = f"""<?xml version="1.0"?>
<robot name="my_scara">
  <!-- the user's own model: base on a pedestal, meshes, a camera on arm 2, a gripper -->
  <link name="world"/>
  <joint name="pedestal" type="fixed"><parent link="world"/><child link="base_link"/>
    <origin xyz="1.0 2.0 0.8" rpy="0 0 0.3"/></joint>
{LINK.format(name="base_link", mass=20)}{LINK.format(name="arm1", mass=5)}{LINK.format(name="arm2", mass=3)}
  <link name="camera"/>
  <link name="gripper"><visual><geometry><cylinder radius="0.02" length="0.1"/></geometry></visual></link>
  <joint name="shoulder" type="revolute"><parent link="base_link"/><child link="arm1"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="100" velocity="3"/><dynamics damping="0.1"/></joint>
  <joint name="elbow" type="revolute"><parent link="arm1"/><child link="arm2"/>
    <origin xyz="0.325 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="80" velocity="3"/></joint>
  <joint name="camera_mount" type="fixed"><parent link="arm2"/><child link="camera"/>
    <origin xyz="0.1 0.05 0.1" rpy="0 1.57 0"/></joint>
  <joint name="gripper_mount" type="fixed"><parent link="arm2"/><child link="gripper"/>
    <origin xyz="0.275 0 -0.05" rpy="0 0 0"/></joint>
</robot>
"""
USER_XACRO = """<?xml version="1.0"?>
<robot name="my_scara" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="arm1_length" value="0.325"/>
  <xacro:macro name="arm" params="name">
    <link name="${name}"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0"
      izz="0.01"/></inertial></link>
  </xacro:macro>
  <link name="base_link"/>
  <xacro:arm name="arm1"/>
  <xacro:arm name="arm2"/>
  <joint name="shoulder" type="continuous"><parent link="base_link"/><child link="arm1"/><axis xyz="0 0 1"/></joint>
  <joint name="elbow" type="revolute"><parent link="arm1"/><child link="arm2"/>
    <origin xyz="${arm1_length} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="3"/></joint>
</robot>
"""


def _elements(text: str, tag: str) -> dict[str, str]:
    root = ET.fromstring(text)
    return {e.get("name"): ET.tostring(e, encoding="unicode").strip() for e in root.findall(tag)}


def _calibration(scara_cpa, tmp_path):
    path = tmp_path / "cal.yaml"
    assert scara_cpa("identify", appendix_a_points(), "--output", path).code == 0
    return path, read_calibration(path)


def test_into_a_urdf_the_chain_is_the_calibrated_one_and_nothing_else_changes(scara_cpa, tmp_path):
    calibration, model = _calibration(scara_cpa, tmp_path)
    mine, out = tmp_path / "my_scara.urdf", tmp_path / "my_scara.calibrated.urdf"
    mine.write_text(USER_URDF)
    run = scara_cpa("urdf", calibration, out, "--into", mine, "--joints", "shoulder,elbow")
    assert run.code == 0, run.err
    before, after = mine.read_text(), out.read_text()
    assert _elements(after, "link") == {**_elements(before, "link"), "target": '<link name="target" />'}
    unchanged = {"pedestal", "camera_mount", "gripper_mount"}
    assert {k: v for k, v in _elements(after, "joint").items() if k in unchanged} == {
        k: v for k, v in _elements(before, "joint").items() if k in unchanged
    }
    shoulder = ET.fromstring(after).find("joint[@name='shoulder']")
    assert shoulder.find("limit").attrib == {"lower": "-2.6", "upper": "2.6", "effort": "100", "velocity": "3"}
    assert shoulder.find("dynamics") is not None
    urdf = yourdfpy.URDF.load(str(out), load_meshes=False, build_scene_graph=True)
    for q in np.deg2rad([[0.0, 0.0], [20.0, -40.0], [-10.0, 100.0], [85.0, -120.0]]):
        urdf.update_cfg({"shoulder": q[0], "elbow": q[1]})
        p_base = urdf.get_transform(frame_to="target", frame_from="base_link")[:3, 3]
        np.testing.assert_allclose(p_base, model.target_in_base(q[None])[0], atol=1e-11)
    # The rest of the user's tree hangs where it did on the links: the camera rides on arm 2.
    urdf.update_cfg({"shoulder": 0.3, "elbow": -0.5})
    arm2_camera = urdf.get_transform(frame_to="camera", frame_from="arm2")
    np.testing.assert_allclose(arm2_camera[:3, 3], [0.1, 0.05, 0.1], atol=1e-12)


def test_into_a_xacro_it_is_expanded_first(scara_cpa, tmp_path):
    calibration, model = _calibration(scara_cpa, tmp_path)
    mine, out = tmp_path / "my_scara.urdf.xacro", tmp_path / "out.urdf"
    mine.write_text(USER_XACRO)
    run = scara_cpa("urdf", calibration, out, "--into", mine, "--joints", "shoulder,elbow")
    assert run.code == 0, run.err
    urdf = yourdfpy.URDF.load(str(out), load_meshes=False, build_scene_graph=True)
    urdf.update_cfg({"shoulder": 0.4, "elbow": -0.9})
    p_base = urdf.get_transform(frame_to="target", frame_from="base_link")[:3, 3]
    np.testing.assert_allclose(p_base, model.target_in_base(np.array([[0.4, -0.9]]))[0], atol=1e-11)
    assert set(_elements(out.read_text(), "link")) == {"base_link", "arm1", "arm2", "target"}


def test_into_refuses_joints_that_do_not_fit(scara_cpa, tmp_path):
    calibration, _ = _calibration(scara_cpa, tmp_path)
    mine, out = tmp_path / "my_scara.urdf", tmp_path / "out.urdf"
    mine.write_text(USER_URDF)
    cases = {
        ("elbow", "shoulder"): "joint shoulder does not follow elbow: give them in chain order",
        ("shoulder",): "--joints names 1 joints, the calibration has 2: name each",
        ("shoulder", "wrist"): "no joint named 'wrist'",
        ("shoulder", "camera_mount"): "joint camera_mount is fixed, the calibration's joint 2 is revolute",
    }
    for joints, message in cases.items():
        run = scara_cpa("urdf", calibration, out, "--into", mine, "--joints", ",".join(joints))
        assert run.code == 2 and message in run.err and not out.exists(), run.err
    (tmp_path / "bad.xacro").write_text("<robot><xacro:include filename='missing.xacro'/></robot>")
    run = scara_cpa("urdf", calibration, out, "--into", tmp_path / "bad.xacro", "--joints", "a,b")
    assert run.code == 2 and "xacro cannot expand it" in run.err and len(run.err.splitlines()) == 1
