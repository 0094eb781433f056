"""A calibration as messages: its base frame, its joint axes and the markers a viewer draws."""

from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, PoseArray, TransformStamped
from scipy.spatial.transform import Rotation
from visualization_msgs.msg import Marker, MarkerArray

from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification.identify import Identification
from scara_cpa_ros.identification.markers import feature_polyline, joint_axes
from scara_cpa_ros.identification.sweeps import RevoluteSweep
from scara_cpa_ros.model.vector_model import VectorModel


def _point(p: np.ndarray) -> Point:
    return Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def _pose(p: np.ndarray, rotation: Rotation) -> Pose:
    x, y, z, w = (float(c) for c in rotation.as_quat())
    pose = Pose(position=_point(p))
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = x, y, z, w
    return pose


def base_transform(model: VectorModel, stamp: Time) -> TransformStamped:
    """T_tracker_base: the base frame scara_base in the tracker frame."""
    T_tracker_base = model.T_tracker_base
    base = TransformStamped()
    base.header.stamp, base.header.frame_id, base.child_frame_id = stamp, TRACKER_FRAME, BASE_FRAME
    t = base.transform.translation
    t.x, t.y, t.z = (float(c) for c in T_tracker_base.translation)
    r = base.transform.rotation
    r.x, r.y, r.z, r.w = (float(c) for c in T_tracker_base.rotation.as_quat())
    return base


def axis_poses(model: VectorModel, stamp: Time) -> PoseArray:
    """Each joint's frame at q = 0, its z axis the joint axis, in the tracker frame."""
    poses = PoseArray(poses=[_pose(axis.p_tracker, axis.R_tracker_joint) for axis in joint_axes(model)])
    poses.header.stamp, poses.header.frame_id = stamp, TRACKER_FRAME
    return poses


def calibration_markers(result: Identification, stamp: Time) -> MarkerArray:
    """For RViz and Foxglove: each sweep's fitted circle (or line), each joint's axis as an arrow."""
    markers = MarkerArray()
    for joint, sweep in result.sweeps.items():
        kind = Marker.LINE_STRIP if isinstance(sweep, RevoluteSweep) else Marker.LINE_LIST
        feature = Marker(ns="fitted_features", id=joint, action=Marker.ADD, type=kind)
        feature.points = [_point(p) for p in feature_polyline(sweep)]
        feature.scale.x = 0.002
        feature.color.r, feature.color.g, feature.color.b, feature.color.a = 0.1, 0.6, 1.0, 1.0
        markers.markers.append(feature)
    for joint, axis in enumerate(joint_axes(result.model), start=1):
        arrow = Marker(ns="joint_axes", id=joint, action=Marker.ADD, type=Marker.ARROW)
        arrow.points = [_point(axis.p_tracker), _point(axis.arrow_tip_tracker)]
        arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.005, 0.01, 0.02
        arrow.color.r, arrow.color.g, arrow.color.b, arrow.color.a = 1.0, 0.4, 0.1, 1.0
        markers.markers.append(arrow)
    for marker in markers.markers:
        marker.header.stamp, marker.header.frame_id = stamp, TRACKER_FRAME
        marker.pose.orientation.w = 1.0
    return markers
