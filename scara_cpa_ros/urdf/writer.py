"""The calibrated kinematics as URDF: the tracker frame, the base frame and each joint, exact."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any

import numpy as np
from scipy.spatial.transform import RigidTransform, Rotation

from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.model.vector_model import REVOLUTE, VectorModel, axis_frame
from scara_cpa_ros.robot.description import RobotDescription

TARGET_LINK = "target"


def joint_origins(model: VectorModel) -> list[RigidTransform]:
    """Per joint k, its frame R_k in the frame of the link before it (the base for joint 1, at
    q_k-1 = 0 the previous joint's frame turned by q), then the target in the last link: the vector
    model's chain as URDF joint origins. A revolute joint's zero offset dtheta_k goes into what
    follows it, so that the URDF joint value is q_k."""
    P = model.parameters
    origins: list[RigidTransform] = []
    after = RigidTransform.identity()
    """Where the next element sits in the last link's frame."""
    for k, kind in enumerate(model.joint_types, start=1):
        R = after.rotation
        if k > 1:
            R = R * Rotation.from_matrix(axis_frame(P[f"I{k}"], P[f"J{k}"]))
        origins.append(RigidTransform.from_components(after.translation, R))
        if kind == REVOLUTE:
            turn = Rotation.from_euler("z", P[f"dtheta{k}"])
            after = RigidTransform.from_components(turn.apply([P[f"a{k}"], 0.0, 0.0]), turn)
        else:
            after = RigidTransform.identity()
    n = model.n_joints
    target = after.translation + np.array([0.0, 0.0, P[f"d{n}"]])
    origins.append(RigidTransform.from_components(target, after.rotation))
    return origins


def _numbers(values: np.ndarray) -> str:
    """Shortest repr of each float that reads back exactly."""
    return " ".join(repr(float(v)) for v in values)


def comment(text: str) -> ET.Element[Any]:
    """An XML comment of `text` (which may hold a file name): XML forbids "--" inside one."""
    return ET.Comment(" " + text.replace("--", "- -") + " ")


def set_origin(joint: ET.Element, T: RigidTransform) -> None:
    """Gives a joint element the origin T, replacing the one it has."""
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    # URDF's rpy is roll, pitch, yaw about the fixed x, y, z axes: scipy's extrinsic "xyz".
    origin.attrib = {"xyz": _numbers(T.translation), "rpy": _numbers(T.rotation.as_euler("xyz"))}


def _joint(robot_xml: ET.Element, name: str, kind: str, parent: str, child: str, T: RigidTransform) -> ET.Element:
    joint = ET.SubElement(robot_xml, "joint", name=name, type=kind)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    set_origin(joint, T)
    return joint


def urdf_text(model: VectorModel, robot: RobotDescription, source: str) -> str:
    """The URDF of a calibration on a robot: root link laser_tracker, a fixed joint to scara_base,
    the robot's joints under their names (links <joint>_link), and the link `target` at the target
    point; limits from the robot description (effort 0: not known to it)."""
    robot_xml = ET.Element("robot", name=f"{robot.name}_calibrated")
    robot_xml.append(comment(f"written by scara-cpa urdf from {source}: the identified vector model"))
    ET.SubElement(robot_xml, "link", name=TRACKER_FRAME)
    _joint(robot_xml, f"{BASE_FRAME}_joint", "fixed", TRACKER_FRAME, BASE_FRAME, model.T_tracker_base)
    ET.SubElement(robot_xml, "link", name=BASE_FRAME)
    parent = BASE_FRAME
    origins = joint_origins(model)
    for joint, T in zip(robot.joints, origins[:-1], strict=True):
        child = f"{joint.name}_link"
        element = _joint(robot_xml, joint.name, joint.type, parent, child, T)
        ET.SubElement(element, "axis", xyz="0 0 1")
        ET.SubElement(element, "limit", lower=repr(joint.lower), upper=repr(joint.upper),
                      velocity=repr(joint.velocity), effort="0")  # fmt: skip
        ET.SubElement(robot_xml, "link", name=child)
        parent = child
    _joint(robot_xml, f"{TARGET_LINK}_joint", "fixed", parent, TARGET_LINK, origins[-1])
    ET.SubElement(robot_xml, "link", name=TARGET_LINK)
    ET.indent(robot_xml)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot_xml, encoding="unicode") + "\n"
