"""`scara-cpa compensate` and `correct-joints`: joint values with which the identified robot reaches
what was asked, refused by line where it cannot."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from scara_cpa_ros.data.points_csv import check_joint_types, read_joints_csv, read_positions_csv, write_joints_csv
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.calibration_file import no_covariance, read_calibration_document
from scara_cpa_ros.identification.uncertainty import ParameterCovariance, position_std
from scara_cpa_ros.model.inverse_kinematics import inverse_kinematics, reach_problems
from scara_cpa_ros.model.joint_correction import correct_joints, task_names
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.robot import RobotDescription, robot_for_joints
from scara_cpa_ros.units import describe_joint_value


def _named(lines: Sequence[int] | np.ndarray, problems: dict[int, str]) -> str:
    """The first three problems by line, and how many more."""
    named = "; ".join(f"line {lines[i]} {why}" for i, why in sorted(problems.items())[:3])
    return named + (f" and {len(problems) - 3} more" if len(problems) > 3 else "")


def _within_limits(
    robot: RobotDescription, q: np.ndarray, lines: Sequence[int] | np.ndarray, path: Path, hint: str
) -> np.ndarray:
    """The joint values turned into the robot's limits; rows that need a joint beyond them refused."""
    turned, outside = robot.into_limits(q)
    problems = {}
    for i in np.flatnonzero(outside.any(axis=1)):
        joint = robot.joints[int(np.flatnonzero(outside[i])[0])]
        problems[int(i)] = f"needs {joint.name} at {describe_joint_value(q[i, robot.joints.index(joint)], joint.type)}"
    if problems:
        raise ScaraCpaError(
            f"{path}: {len(problems)} targets need a joint beyond the limits of the robot {robot.name}: "
            f"{_named(lines, problems)}: {hint}"
        )
    return turned


def _uncertainty_columns(
    model: VectorModel,
    covariance: ParameterCovariance | None,
    q: np.ndarray,
    direction: np.ndarray,
    frame: str,
    path: Path,
) -> dict[str, np.ndarray]:
    """u_x_mm, u_y_mm, u_z_mm: the standard uncertainty of the position the joints q reach in `direction`, in
    `frame`."""
    if covariance is None:
        sys.stderr.write(f"scara-cpa: warning: {no_covariance(path)}\n")
        return {}
    u = position_std(model, covariance, q, frame, direction) * 1e3
    return {f"u_{axis}_mm": u[:, k] for k, axis in enumerate("xyz")}


def compensate(args: argparse.Namespace) -> None:
    calibration = read_calibration_document(args.calibration)
    model, covariance = calibration.model, calibration.covariance
    what = f"the calibration {args.calibration}"
    robot = robot_for_joints(model.joint_types, args.robot, what)[0] if args.robot else None
    p_given, q_fixed, lines, direction = read_positions_csv(args.targets, model.joint_types)
    p_tracker = model.T_tracker_base.apply(p_given) if args.frame == "base" else p_given
    problems = {i: f"is {why}" for i, why in reach_problems(model, p_tracker, q_fixed).items()}
    if problems:
        raise ScaraCpaError(
            f"{args.targets}: {len(problems)} targets out of reach: {_named(lines, problems)}: remove them"
        )
    result = inverse_kinematics(model, p_tracker, q_fixed, elbow=-1 if args.elbow == "negative" else 1)
    if not result.converged.all():
        stuck = ", ".join(str(lines[i]) for i in np.flatnonzero(~result.converged)[:5])
        raise ScaraCpaError(f"{args.targets}: no joint values found for lines {stuck}: check that they are reachable")
    q = model.commanded(result.q, direction)
    if robot is not None:
        q = _within_limits(robot, q, lines, args.targets, "try the other --elbow, or remove them")
    columns = {"error_mm": result.error_m * 1e3}
    columns |= _uncertainty_columns(model, covariance, q, direction, args.frame, args.calibration)
    write_joints_csv(sys.stdout, q, model.joint_types, columns)


def correct(args: argparse.Namespace) -> None:
    calibration = read_calibration_document(args.calibration)
    model, covariance = calibration.model, calibration.covariance
    robot, _ = robot_for_joints(model.joint_types, args.robot, f"the calibration {args.calibration}")
    q_nominal, types, lines, direction = read_joints_csv(args.joints)
    check_joint_types(model.joint_types, types, args.joints)
    names = task_names(model.joint_types)
    outside = robot.outside_limits(q_nominal).any(axis=1)
    if outside.any():
        problems = {int(i): "is beyond the joint limits" for i in np.flatnonzero(outside)}
        raise ScaraCpaError(f"{args.joints}: {len(problems)} poses {_named(lines, problems)} of the robot {robot.name}")
    correction = correct_joints(model, robot.nominal_model(), q_nominal)
    problems = {int(i): "is at a singularity of the identified robot" for i in np.flatnonzero(correction.singular)}
    problems |= {
        int(i): "has no correction: its target is out of the identified robot's reach"
        for i in np.flatnonzero(~correction.converged & ~correction.singular)
    }
    if problems:
        raise ScaraCpaError(f"{args.joints}: {len(problems)} poses cannot be corrected: {_named(lines, problems)}")
    q = _within_limits(robot, model.commanded(correction.q, direction), lines, args.joints,
                       "plan those poses away from the limits")  # fmt: skip
    position = [k for k, name in enumerate(names) if name != "turn"]
    columns = {"error_mm": np.linalg.norm(correction.error[:, position], axis=1) * 1e3}
    if "z" not in names:
        columns["height_mm"] = correction.height_m * 1e3  # the 2R arm's joints cannot change it
    if "turn" in names:
        columns["turn_error_deg"] = np.rad2deg(correction.error[:, names.index("turn")])
    columns |= _uncertainty_columns(model, covariance, q, direction, "base", args.calibration)
    write_joints_csv(sys.stdout, q, model.joint_types, columns)


def add_commands(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("compensate", help="joint values that put the target on requested points")
    p.add_argument("calibration", type=Path, help="calibration YAML from identify --output")
    p.add_argument("targets", type=Path, help="CSV: x_mm,y_mm,z_mm, and values of joints not solved for (q4_deg)")
    p.add_argument("--frame", choices=("tracker", "base"), default="tracker",
                   help="frame of the targets: the tracker's (default) or the robot base frame scara_base")  # fmt: skip
    p.add_argument("--elbow", choices=("negative", "positive"), default="negative", help="sign of q2 wanted")
    p.add_argument("--robot", type=Path,
                   help="robot description: angles turned into its limits, targets beyond them refused")  # fmt: skip
    p.set_defaults(run=compensate)

    p = commands.add_parser("correct-joints", help="joint values planned on the nominal robot, corrected")
    p.add_argument("calibration", type=Path, help="calibration YAML from identify --output")
    p.add_argument("joints", type=Path, help="CSV with q1_deg,q2_deg,... computed with the nominal geometry")
    p.add_argument("--robot", type=Path,
                   help="robot description: nominal geometry, limits (default: shipped for its joints)")  # fmt: skip
    p.set_defaults(run=correct)
