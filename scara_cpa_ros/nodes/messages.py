"""Messages made from the core's values: stamps, joint trajectories, continuous readings, a calibration's
frames and markers; message classes by name."""

from __future__ import annotations

import importlib
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, PointStamped, Pose, PoseArray, TransformStamped
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import PointCloud2, PointField
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification.identify import Identification
from scara_cpa_ros.identification.markers import feature_polyline, joint_axes
from scara_cpa_ros.identification.sweeps import RevoluteSweep
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.robot import trajectory
from scara_cpa_ros.stamps import NS_PER_S, stamp_ns, stamp_parts
from scara_cpa_ros.topics import STREAM_FIELDS


def reading_of(reading: PointStamped) -> tuple[int, np.ndarray]:
    """A geometry_msgs/PointStamped reading's stamp, ns, and position (3,), m."""
    return stamp_ns(reading.header.stamp), np.array([reading.point.x, reading.point.y, reading.point.z])


def to_stamp(ns: int) -> Time:
    sec, nanosec = stamp_parts(ns)
    return Time(sec=sec, nanosec=nanosec)


def to_duration(seconds: float) -> Duration:
    sec, nanosec = stamp_parts(round(seconds * NS_PER_S))
    return Duration(sec=sec, nanosec=nanosec)


def joint_trajectory(joint_names: Sequence[str], points: Sequence[trajectory.Point]) -> JointTrajectory:
    """The trajectory_msgs/JointTrajectory of `points` (header stamp 0: start on receipt, as
    JointTrajectoryController reads it)."""
    return JointTrajectory(
        joint_names=list(joint_names),
        points=[
            JointTrajectoryPoint(
                positions=q.tolist(),
                velocities=[] if v is None else v.tolist(),
                accelerations=[] if a is None else a.tolist(),
                time_from_start=to_duration(time),
            )
            for time, q, v, a in points
        ],
    )


def message_class(type_name: str) -> type:
    """The Python class of a type such as geometry_msgs/msg/PointStamped; a ScaraCpaError if absent."""
    try:
        package, kind, name = type_name.split("/")
        message_type: type = getattr(importlib.import_module(f"{package}.{kind}"), name)
    except (ValueError, ImportError, AttributeError):
        raise ScaraCpaError(f"message type {type_name} is not installed here: leave its topic out") from None
    return message_type


def stream_cloud(first_ns: int, offsets_s: np.ndarray, p: np.ndarray, frame_id: str) -> PointCloud2:
    """A batch of readings p (n, 3), m, taken offsets_s (n,) after first_ns, as a PointCloud2 of float64
    fields x, y, z, t (topics.STREAM_FIELDS)."""
    points = np.column_stack([p, offsets_s]).astype("<f8")
    fields = [PointField(name=name, offset=8 * k, datatype=PointField.FLOAT64, count=1)
              for k, name in enumerate(STREAM_FIELDS)]  # fmt: skip
    cloud = PointCloud2(height=1, width=len(points), fields=fields, is_bigendian=False, point_step=32,
                        row_step=32 * len(points), is_dense=True)  # fmt: skip
    cloud.data = points.tobytes()
    cloud.header.stamp = to_stamp(first_ns)
    cloud.header.frame_id = frame_id
    return cloud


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
