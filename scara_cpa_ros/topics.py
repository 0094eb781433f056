"""Names and contracts every node and tool agree on: topics, services, the measure reply (msg_docs/topics.md)."""

from __future__ import annotations

import re

import numpy as np

from scara_cpa_ros.errors import StreamError

JOINT_STATES = "/joint_states"
"""sensor_msgs/JointState, as ros2_control's joint_state_broadcaster publishes it."""
DEFAULT_CONTROLLER = "scara_controller"
"""The JointTrajectoryController's name: it takes trajectories on /<controller>/joint_trajectory."""
SCARA_STATUS = "/scara/status"
SIM_TRUE_TARGET = "/sim/true_target"
"""Simulation only: the target's true position, from the simulated robot to the simulated tracker."""

TRACKER_POINT = "/laser_tracker/point"
TRACKER_POINT_COVARIANCE = "/laser_tracker/point_covariance"
TRACKER_MEASURE = "/laser_tracker/measure"
TRACKER_STATUS = "/laser_tracker/status"
TRACKER_CONTINUOUS = "/laser_tracker/continuous"
"""std_srvs/SetBool: the tracker's continuous mode on (true) or off."""
TRACKER_STREAM = "/laser_tracker/stream"
"""sensor_msgs/PointCloud2: the continuous mode's readings in batches, fields x, y, z (m) and t (s after the stamp)."""

PLAN = "/sequencer/plan"
SEQUENCER_STATUS = "/sequencer/status"
SEQUENCER_START = "/sequencer/start"
SEQUENCER_PAUSE = "/sequencer/pause"
SEQUENCER_ABORT = "/sequencer/abort"
SEQUENCER_SWEEP = "/sequencer/sweep"
"""std_msgs/String: each continuous sweep's start and end (sequencing.SweepEvent), stamps on the robot's clock."""

RECORDER_STATUS = "/recorder/status"

COMPENSATOR_TRAJECTORY = "/compensator/joint_trajectory"
"""Where a planner sends trajectories made with the robot's nominal geometry, to be corrected."""
COMPENSATOR_STATUS = "/compensator/status"

CALIBRATION_RESULT = "/calibration/result"
CALIBRATION_BASE = "/calibration/base_in_tracker"
CALIBRATION_AXES = "/calibration/joint_axes"
CALIBRATION_STATUS = "/calibration/status"
CALIBRATION_MARKERS = "/calibration/markers"
CALIBRATION_ROBOT_DESCRIPTION = "/calibration/robot_description"
"""The calibrated URDF, latched, as robot_state_publisher shares robot_description."""
CALIBRATION_IDENTIFY = "/calibration/identify"

VERIFICATION_STATUS = "/verification/status"
VERIFICATION_RESULT = "/verification/result"
"""std_msgs/String, latched: the ISO 9283 figures of the pose test (the <bag>.verification.json document)."""

STREAM_FIELDS = ("x", "y", "z", "t")
"""The float64 fields of each point of /laser_tracker/stream, little-endian, 32 bytes a point."""

MAX_JOINTS = 4
"""A SCARA's joints at most: the sweep topics a recorder or an identification node takes by default."""

_SWEEP_PREFIX, _SWEEP_SUFFIX = "/calibration/sweep_", "/pose"
_MEASURED = re.compile(r"^measured stamp_ns=(\d+)$")


def joint_trajectory_topic(controller: str) -> str:
    """Where a JointTrajectoryController named `controller` (relative, or absolute from its leading /) takes
    trajectory_msgs/JointTrajectory. A malformed name stays malformed (`abc/` gives `/abc//joint_trajectory`),
    for rclpy to refuse: it is never read as another."""
    return f"/{controller.removeprefix('/')}/joint_trajectory"


def verification_pose_topic(pass_name: str) -> str:
    """Where the verifier ties each reading of its `pass_name` pass (nominal, compensated) to the joints commanded."""
    return f"/verification/{pass_name}/pose"


def sweep_pose_topic(joint: int) -> str:
    """Where the sequencer ties each accepted reading of joint `joint`'s sweep to its pose."""
    return f"{_SWEEP_PREFIX}{joint}{_SWEEP_SUFFIX}"


def sweep_of_pose_topic(topic: str) -> int | None:
    """The joint k of /calibration/sweep_<k>/pose; None for any other topic."""
    number = topic.removeprefix(_SWEEP_PREFIX).removesuffix(_SWEEP_SUFFIX)
    if topic.startswith(_SWEEP_PREFIX) and topic.endswith(_SWEEP_SUFFIX) and number.isdigit():
        return int(number)
    return None


def measure_reply(stamp_ns: int) -> str:
    """The message of a successful /laser_tracker/measure: the stamp of the reading it published."""
    return f"measured stamp_ns={stamp_ns}"


def measured_stamp_ns(message: str) -> int | None:
    """The reading's stamp in a successful measure reply; None if the message is not one."""
    match = _MEASURED.match(message)
    return int(match.group(1)) if match else None


def stream_points(stamp_ns: int, data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """The stamps (n,), ns, and positions (n, 3), m, of a /laser_tracker/stream batch from its header stamp and
    data; a StreamError for data that is not whole points, or with a time that is not finite."""
    if len(data) % (8 * len(STREAM_FIELDS)):
        raise StreamError(f"a stream batch of {len(data)} bytes is not whole points of {8 * len(STREAM_FIELDS)} bytes")
    points = np.frombuffer(data, dtype="<f8").reshape(-1, len(STREAM_FIELDS))
    if not np.all(np.isfinite(points[:, 3])) or np.any(np.abs(points[:, 3]) > 1e6):
        raise StreamError("a stream batch has a time t that is not finite, or beyond a million seconds")
    return stamp_ns + np.round(points[:, 3] * 1e9).astype(np.int64), points[:, :3].copy()
