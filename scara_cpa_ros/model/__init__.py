"""Geometric models of the robot: the joint-invariant vector model and its inverse kinematics."""

from scara_cpa_ros.model.inverse_kinematics import InverseKinematicsResult, inverse_kinematics
from scara_cpa_ros.model.reading_noise import ReadingNoise
from scara_cpa_ros.model.vector_model import (
    PRISMATIC,
    REVOLUTE,
    ChainFrames,
    VectorModel,
    axis_frame,
    is_joint_error_name,
    joint_code,
    joint_types_from_code,
    parameter_names,
    parameter_unit,
    transmission_names,
)

__all__ = [
    "PRISMATIC",
    "REVOLUTE",
    "ChainFrames",
    "InverseKinematicsResult",
    "ReadingNoise",
    "VectorModel",
    "axis_frame",
    "inverse_kinematics",
    "is_joint_error_name",
    "joint_code",
    "joint_types_from_code",
    "parameter_names",
    "parameter_unit",
    "transmission_names",
]
