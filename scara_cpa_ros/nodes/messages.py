"""Messages made from the core's values: stamps, joint trajectories, continuous readings; message classes by name."""

from __future__ import annotations

import importlib
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped
from sensor_msgs.msg import PointCloud2, PointField
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from scara_cpa_ros.bag.types import decode
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.robot import trajectory
from scara_cpa_ros.stamps import NS_PER_S, stamp_ns, stamp_parts
from scara_cpa_ros.topics import STREAM_FIELDS


def reading_of(reading: PointStamped) -> tuple[int, np.ndarray]:
    """A geometry_msgs/PointStamped reading's stamp, ns, and position (3,), m."""
    return stamp_ns(reading.header.stamp), np.array([reading.point.x, reading.point.y, reading.point.z])


def reading_from_cdr(data: bytes) -> tuple[int, str, tuple[float, float, float]]:
    """A serialized geometry_msgs/PointStamped reading's stamp, ns, frame and position, m. Decoded by rosbags,
    at a third of the cost of rclpy's message classes: the identification node takes streams of kHz."""
    reading = decode(data, "geometry_msgs/msg/PointStamped", "a corrupt reading")
    point = reading.point
    return stamp_ns(reading.header.stamp), reading.header.frame_id, (point.x, point.y, point.z)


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


def stated_covariance(reading: PointStamped, covariance: np.ndarray) -> PoseWithCovarianceStamped:
    """A reading's covariance as the tracker states it (3, 3), m^2, on /laser_tracker/point_covariance: the
    reading's header and position, the x, y, z block of a 6 x 6 covariance (the rotation's rows are 0)."""
    stated = PoseWithCovarianceStamped()
    stated.header = reading.header
    stated.pose.pose.position = reading.point
    stated.pose.pose.orientation.w = 0.0
    full = np.zeros((6, 6))
    full[:3, :3] = covariance
    stated.pose.covariance = full.ravel().tolist()
    return stated
