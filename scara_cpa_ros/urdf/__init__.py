"""The calibrated kinematics in ROS's own form: URDF."""

from scara_cpa_ros.urdf.writer import TARGET_LINK, joint_origins, urdf_text

__all__ = ["TARGET_LINK", "joint_origins", "urdf_text"]
