"""Whether a plan fits its robot (its joints, their limits) and how long its campaign takes."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scara_cpa_ros.errors import PlanFileError
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.robot.robot_file import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing.continuous import (
    LEAD_S,
    approach_away,
    approach_pose,
    ramp_length,
    start_pose,
    sweep_trajectory,
)
from scara_cpa_ros.sequencing.plan import ContinuousSweep, Plan
from scara_cpa_ros.sequencing.plan_file import read_plan
from scara_cpa_ros.sequencing.standstill import DEFAULT_DWELL_S, FAST_POINT_S
from scara_cpa_ros.units import describe_joint_value


def check_plan_fits(plan: Plan, joint_names: tuple[str, ...], robot: RobotDescription, plan_path: Path) -> None:
    """Refuses a plan whose joints are not the robot's, or with a stop outside the joints' limits."""
    if joint_names != robot.joint_names or plan.joint_types != robot.joint_types:
        ours = ", ".join(f"{n} ({t})" for n, t in zip(joint_names, plan.joint_types, strict=True))
        theirs = ", ".join(f"{j.name} ({j.type})" for j in robot.joints)
        raise PlanFileError(
            f"{plan_path}: its joints {ours} are not those of the robot {robot.name}, {theirs}: "
            "give this robot's plan, or the plan's robot description"
        )
    outside = robot.outside_limits(plan.q)
    if outside.any():
        stop, joint = np.argwhere(outside)[0]
        j = robot.joints[joint]
        raise PlanFileError(
            f"{plan_path}: stop {stop + 1} puts {j.name} at {describe_joint_value(plan.q[stop, joint], j.type)}, "
            f"outside its limits {j.limits} (robot {robot.name}; {int(outside.any(axis=1).sum())} stops outside): "
            "change the plan"
        )
    for sweep in plan.continuous:
        _check_continuous_fits(sweep, robot, plan_path)


def _check_continuous_fits(sweep: ContinuousSweep, robot: RobotDescription, plan_path: Path) -> None:
    """The sweep's speed within its joint's, and the whole move (the ramps to and from that speed beyond
    `low` and `high`) within the limits, the other joints' home too."""
    j = robot.joints[sweep.joint - 1]
    where = f"{plan_path}: the continuous sweep of {j.name}"
    if sweep.speed > j.velocity:
        raise PlanFileError(
            f"{where} runs at {describe_joint_value(sweep.speed, j.type)}/s, faster than its limit "
            f"{describe_joint_value(j.velocity, j.type)}/s: lower the speed"
        )
    for k, held in enumerate(robot.joints):
        if k != sweep.joint - 1 and sweep.home[k] - approach_away(held.type) < held.lower:
            raise PlanFileError(
                f"{where} holds {held.name} at {describe_joint_value(sweep.home[k], held.type)}, less than "
                f"{describe_joint_value(approach_away(held.type), held.type)} above its lower limit: the sweep "
                "approaches a held joint from below; move its home off the limit"
            )
    ramp = ramp_length(sweep, j)
    reach = sweep.ends(ramp)
    outside = robot.outside_limits(reach)
    if outside.any():
        end, joint = np.argwhere(outside)[0]
        other = robot.joints[joint]
        raise PlanFileError(
            f"{where} puts {other.name} at {describe_joint_value(reach[end, joint], other.type)}"
            f" (with {describe_joint_value(ramp, j.type)} to reach its speed), outside its limits {other.limits}: "
            "narrow the sweep or lower its speed"
        )


def read_plan_for_robot(
    plan_path: Path, robot_path: Path | None = None
) -> tuple[Plan, tuple[str, ...], RobotDescription, Path]:
    """The plan, its joint names, and its robot (the shipped one for its joints unless a description is
    given), the plan checked against the robot; and the robot description's path."""
    plan, names = read_plan(plan_path)
    robot_path = robot_path or shipped_robot_file(plan.joint_types)
    robot = read_robot(robot_path)
    check_plan_fits(plan, names, robot, plan_path)
    return plan, names, robot, robot_path


@dataclass(frozen=True)
class StopTiming:
    """What a stop takes beside the move, in the robot's seconds: the dwell before and after the reading (the
    sequencer's dwell_s times the time scale), the robot's settling (the simulator's is about 0.06 s, a
    real robot's may be longer) and the tracker's measurement; and, in wall seconds, the graph's own
    latency (the joint state that shows the robot still, the tracker's answer, the sequencer's next look)."""

    dwell_s: float = DEFAULT_DWELL_S
    measurement_s: float = FAST_POINT_S
    settle_s: float = 0.06
    latency_s: float = 0.03


def campaign_duration_s(
    plan: Plan, robot: RobotDescription, timing: StopTiming, time_scale: float = 1.0, start: np.ndarray | None = None
) -> float:
    """The campaign's estimated wall time, s: each move within the joint limits, from `start` (default: every
    joint at 0) to the first stop and then stop to stop, each stop's settling, dwell and measurement, then
    each continuous sweep's approach and start poses and the sweep from there and back, at `time_scale` robot
    seconds a wall second; and each arrival's and sweep's latency (a sweep streams the robot at rest LEAD_S
    before its trajectory and as long after)."""
    starts = [(approach_pose(s, robot), start_pose(s, robot.joints[s.joint - 1])) for s in plan.continuous]
    poses = np.vstack([np.zeros(len(plan.joint_types)) if start is None else start, plan.q, *itertools.chain(*starts)])
    moves = sum(robot.move_duration(a, b) for a, b in itertools.pairwise(poses))
    sweeps = sum(sweep_trajectory(s, robot.joints[s.joint - 1])[-1][0] for s in plan.continuous)
    stop_s = timing.settle_s + 2 * timing.dwell_s + timing.measurement_s
    sweep_s = 2 * timing.settle_s + 3 * timing.dwell_s  # its approach pose (a dwell there), then its start pose
    robot_s = moves + sweeps + len(plan) * stop_s + len(plan.continuous) * sweep_s
    arrivals = len(plan) + 2 * len(plan.continuous)
    return robot_s / time_scale + arrivals * timing.latency_s + 2 * len(plan.continuous) * LEAD_S
