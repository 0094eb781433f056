"""Joint trajectories on the robot's terms: what a controller accepts of one (in the robot description's
joint order), and a trajectory planned on the nominal robot corrected for the identified one."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from scara_cpa_ros.errors import TrajectoryError
from scara_cpa_ros.model.joint_correction import correct_joints, velocity_map
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.robot.approach import recorded_approach
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.stamps import NS_PER_S, stamp_ns
from scara_cpa_ros.units import describe_joint_value

Point = tuple[float, np.ndarray, np.ndarray | None, np.ndarray | None]
"""A trajectory point: time from the start (s), positions, velocities and accelerations (None: not given)."""
MIN_MOVE_S = 0.05
"""The shortest time_from_start commanded: a controller takes a point due now as a jump."""
MOVED = 1e-12
"""A joint whose position changes by this between two points (rad, m) moves there: a trajectory's points are
where it goes, no encoder's noise."""


def rest_to_rest(robot: RobotDescription, start: np.ndarray, goal: np.ndarray) -> Point:
    """One point at rest at `goal`, reached in the time the joint limits allow from `start` (at least
    MIN_MOVE_S), as a stop is commanded."""
    goal = np.asarray(goal, dtype=float)
    return max(robot.move_duration(start, goal), MIN_MOVE_S), goal, np.zeros_like(goal), None


def trajectory_points(trajectory: Any, robot: RobotDescription) -> list[Point]:
    """Each point of a trajectory_msgs/JointTrajectory, in the robot's joint order; a TrajectoryError
    says why the trajectory is refused."""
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
        time = stamp_ns(point.time_from_start) / NS_PER_S
        q = np.array(point.positions, dtype=float)
        v = np.array(point.velocities, dtype=float)
        a = np.array(point.accelerations, dtype=float)
        if len(q) != len(names) or len(v) not in (0, len(names)) or len(a) not in (0, len(names)):
            counts = f"{len(q)} positions, {len(v)} velocities, {len(a)} accelerations"
            raise TrajectoryError(f"point {index}: {counts} for {len(names)} joints")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a)) and math.isfinite(time)):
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
                f"{joint.limits}"
            )
        points.append((time, q, v[order] if len(v) else None, a[order] if len(a) else None))
    return points


def approach_directions(
    points: list[Point], q_from: np.ndarray | None, rest_keeps_approach: bool = False
) -> np.ndarray:
    """(N, n) the way each joint comes to each point: the sign of its velocity there; at rest there 0, unknown,
    unless `rest_keeps_approach`: then the sign of its move from the point before, or from `q_from` (where the
    robot is) for the first, and 0 where neither tells. Unknown by default because a controller that overshoots
    and settles back takes the lost motion back with it, as the sequencer sees at its stops (ApproachSides); the
    compensator commands before the robot settles and cannot see it."""
    q = np.array([point[1] for point in points])
    v = np.array([np.zeros(q.shape[1]) if point[2] is None else point[2] for point in points])
    if not rest_keeps_approach:
        return np.asarray(np.sign(v))
    before = np.vstack([q[:1] if q_from is None else np.asarray(q_from)[None, :], q[:-1]])
    return np.asarray(np.where(v != 0, np.sign(v), np.sign(q - before)))


def reversal_travels(points: list[Point], robot: RobotDescription, directions: np.ndarray,
                     q_from: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """(N, n) each joint's travel along the trajectory since its last reversal at each point (from `q_from`,
    where the robot is, if known), as the sequencer counts it at its stops (robot.approach): NaN where
    it is not known (before a reversal that followed a long leg, or against the way `directions` says the
    joint comes), its lost motion then taken up on its side."""
    q = np.array([point[1] for point in points])
    path = q if q_from is None else np.vstack([np.asarray(q_from, dtype=float)[None, :], q])
    sides, travels = recorded_approach(path, robot.joint_types, np.full(q.shape[1], MOVED))
    return np.asarray(np.where(sides[-len(q) :] == np.sign(directions), travels[-len(q) :], np.nan))


def correct_trajectory(
    points: list[Point], identified: VectorModel, robot: RobotDescription, q_from: np.ndarray | None = None,
    rest_keeps_approach: bool = False,
) -> list[Point]:  # fmt: skip
    """The trajectory with which the identified robot does what the robot's nominal geometry would do with
    `points`: positions corrected (correct_joints), each joint's lost motion taken off in the way it comes
    to the point (approach_directions, with `q_from`, the robot's joints now, if known), velocities and
    accelerations through the Jacobians (velocity_map). A TrajectoryError names the first point that cannot
    be corrected; nothing is half-corrected."""
    nominal = robot.nominal_model()
    q_nominal = np.array([q for _, q, _, _ in points])
    correction = correct_joints(identified, nominal, q_nominal)
    for index in range(len(points)):
        if correction.singular[index] or not correction.converged[index]:
            why = "at a singularity" if correction.singular[index] else "out of reach"
            raise TrajectoryError(f"point {index + 1}: {why} of the identified robot: trajectory not forwarded")
    directions = approach_directions(points, q_from, rest_keeps_approach)
    commanded = identified.commanded(correction.q, directions, reversal_travels(points, robot, directions, q_from))
    beyond = robot.outside_limits(commanded)
    if beyond.any():
        index, j = (int(v) for v in np.argwhere(beyond)[0])
        joint = robot.joints[j]
        value = describe_joint_value(commanded[index, j], joint.type)
        raise TrajectoryError(
            f"point {index + 1}: corrected, {joint.name} is at {value}, beyond its limits: trajectory not forwarded"
        )
    M = velocity_map(identified, nominal, q_nominal, correction.q)
    return [
        (time, q, None if v is None else M[i] @ v, None if a is None else M[i] @ a)
        for i, ((time, _, v, a), q) in enumerate(zip(points, commanded, strict=True))
    ]
