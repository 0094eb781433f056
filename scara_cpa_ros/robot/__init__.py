"""The robot description: joints with their limits and the nominal geometry, read from a YAML file."""

from scara_cpa_ros.robot.description import RobotDescription, RobotJoint, in_joint_order, move_duration
from scara_cpa_ros.robot.robot_file import (
    FORMAT,
    FORMAT_VERSION,
    SERIAL,
    SERIAL_FORM,
    read_robot,
    robot_for_joints,
    robot_from_document,
    shipped_robot_file,
)

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "SERIAL",
    "SERIAL_FORM",
    "RobotDescription",
    "RobotJoint",
    "in_joint_order",
    "move_duration",
    "read_robot",
    "robot_for_joints",
    "robot_from_document",
    "shipped_robot_file",
]
