"""What the simulated controller accepts of a joint trajectory, in the robot description's joint order."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.units import describe_joint_value


class TrajectoryError(ScaraCpaError):
    """A trajectory the controller refuses: unknown joints, non-finite values, beyond the limits."""


def trajectory_points(trajectory: Any, robot: RobotDescription) -> list[tuple[float, np.ndarray, np.ndarray | None]]:
    """Each point of a trajectory_msgs/JointTrajectory as (time from start in s, positions, velocities or
    None), in the robot's joint order; a TrajectoryError says why the trajectory is refused."""
    names = list(trajectory.joint_names)
    unknown = [n for n in names if n not in robot.joint_names]
    if unknown or len(set(names)) != len(names):
        what = f"{unknown} are not" if unknown else "a name repeated: they are not"
        raise TrajectoryError(f"joints {names}: {what} this robot's {list(robot.joint_names)}")
    missing = [n for n in robot.joint_names if n not in names]
    if missing:
        raise TrajectoryError(f"joints {missing} missing: give every joint of {list(robot.joint_names)}")
    if not trajectory.points:
        raise TrajectoryError("no points")
    order = [names.index(n) for n in robot.joint_names]
    points, before = [], -1.0
    for index, point in enumerate(trajectory.points, start=1):
        time = point.time_from_start.sec + point.time_from_start.nanosec / NS_PER_S
        q = np.array(point.positions, dtype=float)
        v = np.array(point.velocities, dtype=float)
        if len(q) != len(names) or len(v) not in (0, len(names)):
            raise TrajectoryError(f"point {index}: {len(q)} positions, {len(v)} velocities for {len(names)} joints")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)) and math.isfinite(time)):
            raise TrajectoryError(f"point {index}: a value is not finite")
        if time <= before or time < 0:
            raise TrajectoryError(f"point {index}: time_from_start {time:g} s does not increase")
        before = time
        q = q[order]
        outside = robot.outside_limits(q)[0]
        if outside.any():
            j = int(np.flatnonzero(outside)[0])
            joint, value = robot.joints[j], q[j]
            raise TrajectoryError(
                f"point {index}: {joint.name} at {describe_joint_value(value, joint.type)} is beyond its limits "
                f"{describe_joint_value(joint.lower, joint.type)} to {describe_joint_value(joint.upper, joint.type)}"
            )
        points.append((time, q, v[order] if len(v) else None))
    return points
