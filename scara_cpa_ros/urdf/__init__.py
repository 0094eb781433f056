"""The calibrated kinematics in ROS's own form: URDF, on its own or put into the user's."""

from scara_cpa_ros.urdf.merge import merged_urdf, read_robot_xml
from scara_cpa_ros.urdf.writer import TARGET_LINK, joint_origins, set_origin, urdf_text

__all__ = ["TARGET_LINK", "joint_origins", "merged_urdf", "read_robot_xml", "set_origin", "urdf_text"]
