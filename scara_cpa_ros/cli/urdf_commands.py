"""`scara-cpa urdf`: the calibrated kinematics as a URDF that robot_state_publisher, MoveIt or a viewer reads."""

from __future__ import annotations

import argparse
from pathlib import Path

from scara_cpa_ros.files import write_outputs
from scara_cpa_ros.identification.calibration_file import read_calibration
from scara_cpa_ros.robot import robot_for_joints
from scara_cpa_ros.urdf import urdf_text


def urdf(args: argparse.Namespace) -> None:
    model = read_calibration(args.calibration)
    robot, robot_path = robot_for_joints(model.joint_types, args.robot, f"the calibration {args.calibration}")
    text = urdf_text(model, robot, str(args.calibration))
    write_outputs([(args.output, text)], [args.calibration, robot_path], force=args.force)
    print(f"wrote {args.output}: laser_tracker -> scara_base -> {' -> '.join(robot.joint_names)} -> target "
          f"(robot {robot.name})")  # fmt: skip


def add_commands(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("urdf", help="the calibrated kinematics as URDF (laser_tracker to target)")
    p.add_argument("calibration", type=Path, help="calibration YAML from identify --output")
    p.add_argument("output", type=Path, help="URDF file to write")
    p.add_argument("--robot", type=Path,
                   help="robot description: joint names, limits (default: the shipped one for its joints)")  # fmt: skip
    p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.set_defaults(run=urdf)
