"""`scara-cpa check-tracker` and `check-robot`: the hardware against what a campaign needs, before one."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from scara_cpa_ros.checks import all_passed, robot_clauses, settle_times, tracker_clauses, tracker_figures
from scara_cpa_ros.checks.robot_check import SETTLE_TIMEOUT_S
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.graph import check_domain_id
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.topics import DEFAULT_CONTROLLER, JOINT_STATES


def _on_graph(args: argparse.Namespace, make: Callable[[], Any], work: Callable[[Any, Any], int]) -> int:
    """Runs `work(node, executor)` with a node made by `make` on the domain asked for (ROS_DOMAIN_ID by
    default), with the discovery range of the environment: a real device is usually on another host."""
    if args.domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(check_domain_id(args.domain_id))
    from scara_cpa_ros.nodes.base import in_this_process

    return in_this_process(make, work)


def check_tracker(args: argparse.Namespace) -> int:
    if not 2 <= args.samples <= 10_000:
        raise ScaraCpaError(f"--samples {args.samples}: give 2 to 10000 measurements")
    from scara_cpa_ros.nodes.tracker_probe import SERVICE_WAIT_S, TrackerProbe

    def work(probe: TrackerProbe, executor: Any) -> int:
        observation = probe.probe(executor, args.samples)
        if not observation.service_found:
            domain = os.environ.get("ROS_DOMAIN_ID", "0")
            raise ScaraCpaError(
                f"no tracker answers /laser_tracker/measure within {SERVICE_WAIT_S:g} s on ROS domain {domain}: "
                "start its driver, or give its --domain-id"
            )
        clauses = tracker_clauses(observation)
        for clause in clauses:
            print(clause.line())
        figures = tracker_figures(observation)
        if figures is not None:
            std = ", ".join(f"{v * 1e6:.1f}" for v in figures.std_m)
            print(f"noise of {figures.readings} readings of the still target: std x, y, z {std} um; "
                  f"largest distance to their mean {figures.spread_m * 1e6:.1f} um")  # fmt: skip
            print(f"reply latency: median {figures.latency_median_s * 1e3:.1f} ms, "
                  f"max {figures.latency_max_s * 1e3:.1f} ms")  # fmt: skip
        passed = all_passed(clauses)
        print("the tracker meets the contract (msg_docs/tracker_driver.md)" if passed
              else "the tracker does not meet the contract: see FAIL above and msg_docs/tracker_driver.md")  # fmt: skip
        return 0 if passed else 1

    return _on_graph(args, TrackerProbe, work)


def check_robot(args: argparse.Namespace) -> int:
    if not 0.1 <= args.settle_timeout <= 600:
        raise ScaraCpaError(f"--settle-timeout {args.settle_timeout:g}: give 0.1 to 600 s")
    robot_path = args.robot or shipped_robot_file(("revolute", "revolute"))
    robot = read_robot(robot_path)
    from scara_cpa_ros.nodes.robot_probe import STATES_WAIT_S, RobotProbe

    def work(probe: RobotProbe, executor: Any) -> int:
        observation = probe.probe(executor)
        if not observation.samples:
            domain = os.environ.get("ROS_DOMAIN_ID", "0")
            raise ScaraCpaError(
                f"no joint states on {JOINT_STATES} within {STATES_WAIT_S:g} s on ROS domain {domain}: "
                "start the robot's driver (joint_state_broadcaster), or give its --domain-id"
            )
        clauses = robot_clauses(observation, robot)
        for clause in clauses:
            print(clause.line())
        for name, times in settle_times(observation, robot).items():
            print(f"{name}: still {', '.join(f'{t:.3f}' for t in times)} s after the end of each planned move "
                  "(out and back)")  # fmt: skip
        passed = all_passed(clauses)
        print(f"the robot meets what a campaign needs ({robot.name}, {robot_path})" if passed
              else "the robot does not meet what a campaign needs: see FAIL above")  # fmt: skip
        return 0 if passed else 1

    return _on_graph(args, lambda: RobotProbe(robot, args.controller, args.settle_timeout), work)


def add_commands(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("check-tracker", help="a running tracker driver against its contract, with its noise")
    p.add_argument("--domain-id", type=int, help="ROS domain of the tracker (default: ROS_DOMAIN_ID)")
    p.add_argument("--samples", type=int, default=20, help="measurements of the still target (default 20)")
    p.set_defaults(run=check_tracker)

    p = commands.add_parser("check-robot", help="a running robot: joint states, a small move of each joint, standstill")
    p.add_argument("--domain-id", type=int, help="ROS domain of the robot (default: ROS_DOMAIN_ID)")
    p.add_argument("--robot", type=Path, help="robot description (default: config/paper_robot.yaml)")
    p.add_argument("--controller", default=DEFAULT_CONTROLLER,
                   help="its JointTrajectoryController (default: scara_controller)")  # fmt: skip
    p.add_argument("--settle-timeout", type=float, default=SETTLE_TIMEOUT_S,
                   help=f"seconds it has to stand still after each move (default {SETTLE_TIMEOUT_S:g})")  # fmt: skip
    p.set_defaults(run=check_robot)
