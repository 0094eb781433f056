"""`scara-cpa campaign`, `launch` and `replay`: the ROS graph, as processes on an isolated domain."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from scara_cpa_ros.cli.campaign_nodes import campaign_nodes, simulated_truth, with_joint_errors
from scara_cpa_ros.cli.campaign_options import STARTUP_S, TIME_SCALE, TRACKERS, CampaignOptions
from scara_cpa_ros.cli.campaign_session import CampaignSession, setting_up
from scara_cpa_ros.cli.identify_commands import add_method_option
from scara_cpa_ros.cli.registry_commands import add_registry_option, campaign_serial, record_campaign
from scara_cpa_ros.cli.report_commands import write_report
from scara_cpa_ros.cli.tables import parameter_table
from scara_cpa_ros.graph import graph_environment
from scara_cpa_ros.identification.adjustment import express_in_gauge_of
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.identification.uncertainty import position_std
from scara_cpa_ros.model.vector_model import PRISMATIC, VectorModel
from scara_cpa_ros.registry import display, registry_url
from scara_cpa_ros.sim.campaign import validation_plan
from scara_cpa_ros.sim.joint_errors import seeded
from scara_cpa_ros.sim.repeatability import simulated_repeatability
from scara_cpa_ros.units import describe_joint_value
from scara_cpa_ros.verification import PASSES, summary_table


def _report(options: CampaignOptions, truth: VectorModel, document: CalibrationDocument,
            rng: np.random.Generator) -> None:  # fmt: skip
    model = document.model
    check = validation_plan(options.plan, 500, rng)
    truth_here = express_in_gauge_of(truth, model, check.q)
    print(f"\ncalibration (method {document.method}, {document.points} points) beside the simulator's truth:")
    print(parameter_table(model, document.std, truth_here))
    # Each joint comes to a pose one way or the other (its lost motion taken up), and the prediction is told which.
    direction = np.sign(rng.uniform(-1.0, 1.0, check.q.shape)) if truth.lost_motion.any() else np.zeros(check.q.shape)
    predicted = model.target_in_tracker(model.approached(check.q, direction))
    error = predicted - truth.target_in_tracker(truth.approached(check.q, direction))
    errors = np.linalg.norm(error, axis=1)
    covered = ""
    if document.covariance is not None:  # how honest the calibration's u is, where the truth is known
        u = position_std(model, document.covariance, check.q, direction=direction)
        covered = f"; 2u holds {np.mean(np.abs(error) <= 2 * u):.0%} of the coordinates"
    print(f"prediction error at {len(check)} random validation poses against the true robot: "
          f"mean {errors.mean() * 1e3:.4f} mm, max {errors.max() * 1e3:.4f} mm{covered}")  # fmt: skip
    if document.overall is not None:
        print(f"residuals on the campaign's points: mean {document.overall.mean_m * 1e3:.4f} mm, "
              f"max {document.overall.max_m * 1e3:.4f} mm")  # fmt: skip
    for warning in document.warnings:  # the identification's (lack of fit, ...): said, never hidden
        sys.stderr.write(f"scara-cpa: warning: {warning}\n")
    if document.time_offset is not None:
        offset = document.time_offset
        std = "" if offset.std_s is None else f" (std {offset.std_s * 1e3:.4f} ms)"
        print(f"tracker clock offset: identified {offset.value_s * 1e3:.4f} ms{std}, simulated "
              f"{options.tracker_clock_offset_s * 1e3:.4f} ms")  # fmt: skip


def _expected_repeatability(options: CampaignOptions, truth: VectorModel, rng: np.random.Generator) -> None:
    """What RP the simulator's repeatability, read through the tracker's noise, gives a test of as many cycles."""
    test = options.pose_test
    assert test is not None
    planar = PRISMATIC not in options.robot.joint_types
    rp = simulated_repeatability(truth, test.positions.q, test.cycles, planar, rng)
    low, middle, high = np.percentile(rp, [5, 50, 95]) * 1e3
    print(f"the simulator's repeatability through the tracker's noise gives RP {middle:.4f} mm "
          f"(90 % of {test.cycles}-cycle tests within {low:.4f}-{high:.4f} mm)")  # fmt: skip


def _print_check(options: CampaignOptions, registry: str) -> None:
    """What the campaign would do, without a graph: the plan's sweeps, its robot, the time it takes."""
    plan, robot = options.plan, options.robot
    print(f"plan {options.plan_path}: {len(plan)} stops for the robot {robot.name} ({options.robot_path}), "
          "every stop within the joint limits")  # fmt: skip
    for sweep in sorted(set(int(k) for k in plan.sweep)):
        rows = plan.sweep == sweep
        joint = robot.joints[sweep - 1]
        values = plan.q[rows, sweep - 1]
        low, high = (describe_joint_value(v, joint.type) for v in (values.min(), values.max()))
        print(f"  sweep {sweep} ({joint.name}): {int(rows.sum())} stops from {low} to {high}, "
              f"{int(plan.repeated[rows].sum())} measured twice")  # fmt: skip
    for number, continuous in enumerate(plan.continuous, start=1):
        joint = robot.joints[continuous.joint - 1]
        values = (continuous.low, continuous.high, continuous.speed)
        low, high, speed = (describe_joint_value(v, joint.type) for v in values)
        print(f"  continuous sweep {number} ({joint.name}): from {low} to {high} and back at {speed}/s, the "
              "tracker streaming")  # fmt: skip
    if options.pose_test is not None:
        test = options.pose_test
        print(f"  verification: ISO 9283 pose test at P1-P5 ({2 * test.positions.half_size_m * 1e3:.0f} mm "
              f"across), {test.cycles} cycles, nominal then compensated: {len(PASSES) * len(test)} stops")  # fmt: skip
    print(f"estimated wall time at time scale {options.time_scale:g}: {options.estimate_s:.0f} s "
          f"(start-up {STARTUP_S:.0f} s included); timeout {options.timeout_s:.0f} s")  # fmt: skip
    print(registry)
    print("check passed; no graph started")


def _print_start(options: CampaignOptions, registry_line: str) -> None:
    swept = f" and {len(options.plan.continuous)} continuous sweeps" if options.plan.continuous else ""
    print(f"campaign on ROS domain {options.domain} (localhost only), plan {options.plan_path}, "
          f"{len(options.plan)} stops{swept}, time scale {options.time_scale:g}, about {options.estimate_s:.0f} s, "
          f"logs in {options.files.logs}")  # fmt: skip
    print(registry_line)
    if options.tracker == "emscon":
        simulated_hz = 1000.0 / options.time_scale
        print(f"tracker: emscon_sim read by leica_tracker through emScon TPI on loopback; its stream at most 1 kHz "
              f"of wall time ({simulated_hz:g} Hz simulated at time scale {options.time_scale:g})")  # fmt: skip


def campaign(args: argparse.Namespace) -> int:
    with setting_up():
        options = CampaignOptions.of(args)
        rng = np.random.default_rng(options.seed)
        truth = simulated_truth(options.robot, options.robot_path, rng)
        if options.sim_joint_errors:
            truth = with_joint_errors(truth, seeded(truth.joint_types, options.seed, options.robot.gear_ratios))
        registry = registry_url(args.registry)
        serial = campaign_serial(options.robot, options.seed)
        recorded_as = f"robot {serial}" if serial else "not recorded: the robot description has no serial"
        registry_line = f"registry: {display(registry)} ({recorded_as})"
        if args.check:
            _print_check(options, registry_line)
            return 0
        started = time.monotonic()
        files = options.files
        _print_start(options, registry_line)
        nodes = campaign_nodes(options, truth)
        session = CampaignSession(options)
    with session.running(nodes):
        deadline = time.monotonic() + options.timeout_s
        document = session.run_until_calibrated(deadline)
        verification = session.run_until_verified(deadline) if options.pose_test is not None else None
    try:
        _report(options, truth, document, rng)
        if verification is not None:
            print("\n" + summary_table(verification))
            _expected_repeatability(options, truth, rng)
            print(f"verification: {files.verification}")
        print(f"bag: {files.bag}\ncalibration: {files.calibration}")
        print(write_report(files.bag, files.report, options.robot_path))
        robot = (options.robot, options.robot_path)
        recorded = record_campaign(registry, serial, robot, files.calibration, files.bag)
    except KeyboardInterrupt:
        print(
            f"interrupted after every node stopped; the bag {files.bag} is complete and its calibration written; "
            f"make what is missing with scara-cpa report {files.bag} and scara-cpa registry add",
            file=sys.stderr,
        )
        raise
    print(f"wall time: {time.monotonic() - started:.1f} s")
    return 0 if recorded else 1


def launch(args: argparse.Namespace) -> None:
    with setting_up():
        options = CampaignOptions.of(args)
        truth = simulated_truth(options.robot, options.robot_path, np.random.default_rng(options.seed))
        print(f"graph on ROS domain {options.domain} (localhost only); Ctrl-C stops every node")
        nodes = campaign_nodes(options, truth)
        session = CampaignSession(options)
    try:
        session.start(nodes)
        session.wait_for_recording()
        session.run_until_calibrated(float("inf"))
        print(f"calibration published on /calibration/result and written to {options.files.calibration}")
        if options.pose_test is not None:
            print(summary_table(session.run_until_verified(float("inf"))))
        print("Ctrl-C to stop")
        while True:
            session.spin(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        session.close()
        print(f"every node stopped; {session.bag_left()}", file=sys.stderr)


def replay(args: argparse.Namespace) -> int:
    from scara_cpa_ros.nodes.player import main as player_main

    if args.domain_id is not None:
        os.environ.update(graph_environment(args.domain_id))
    ros_args = ["--ros-args", "-p", f"bag:={args.bag}", "-p", f"rate:={args.rate!r}",
                "-p", f"wait_for_subscribers_s:={args.wait_for_subscribers!r}"]  # fmt: skip
    if args.topics:
        ros_args += ["-p", f"topics:=[{','.join(args.topics)}]"]
    return player_main(ros_args)  # the player says itself what went wrong


def graph_options(p: argparse.ArgumentParser, robot_default: str) -> None:
    """The options of a simulated graph: its robot, its seed, where its bag goes, its domain and clocks."""
    p.add_argument("--robot", type=Path, help=f"robot description YAML (default: {robot_default})")
    p.add_argument("--seed", type=int, default=1, help="seed of the simulated robot's defects and of the noise")
    p.add_argument("--bag-directory", type=Path, default=Path("bags"), help="where the bag goes (default: bags)")
    p.add_argument("--name", help="bag name (default: campaign_<date>_<time>)")
    p.add_argument("--domain-id", type=int, help="ROS domain (default: one of 100-199 from the process id)")
    p.add_argument("--time-scale", type=float, default=TIME_SCALE,
                   help=f"simulated seconds per wall second (default {TIME_SCALE:g}; real hardware: 1)")  # fmt: skip
    p.add_argument("--beam-breaks", type=float, default=0.02, help="probability of a lost reading (default 0.02)")
    p.add_argument("--tracker", choices=TRACKERS, default="sim",
                   help="the simulated tracker: sim (tracker_sim, on the ROS graph) or emscon (emscon_sim, an "
                        "emScon TPI server on loopback, read by the leica_tracker driver; default sim)")  # fmt: skip
    p.add_argument("--tracker-clock-offset-ms", type=float, default=0.0,
                   help="the simulated tracker's clock ahead of the robot's, ms (default 0; a continuous plan "
                        "identifies it)")  # fmt: skip
    p.add_argument("--sim-joint-errors", action=argparse.BooleanOptionalAction, default=True,
                   help="the simulated arm's joints have errors beyond geometry, drawn from the seed: harmonic "
                        "drives' transmission errors and lost motion, as a real arm's (default: on; "
                        "--no-sim-joint-errors for a purely geometric arm)")  # fmt: skip


def _campaign_options(p: argparse.ArgumentParser) -> None:
    graph_options(p, "the shipped one for the plan's joints")
    p.add_argument("--plan", type=Path, help="plan YAML (default: the paper's, config/paper_plan.yaml)")
    add_method_option(p, "the identification node's method")
    p.add_argument("--joint-errors", default="auto", metavar="none|auto|K",
                   help="joint errors beyond geometry the identification node fits, as identify --joint-errors "
                        "(default auto: the orders the data support)")  # fmt: skip
    p.add_argument(
        "--verify-cycles",
        type=int,
        default=30,
        help="cycles of the ISO 9283 pose test after the identification (default 30, the standard's)",
    )
    p.add_argument("--no-verify", action="store_true", help="skip the pose test (no compensator, no verifier)")


def add_commands(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("campaign", help="a full simulated calibration campaign on its own ROS graph")
    _campaign_options(p)
    p.add_argument(
        "--timeout",
        type=float,
        help="give up after this many seconds (default: twice the plan's estimate, and a minute)",
    )
    p.add_argument("--check", action="store_true",
                   help="check the plan and options, print its sweeps and estimated time, start nothing")  # fmt: skip
    add_registry_option(p)
    p.set_defaults(run=campaign)

    p = commands.add_parser("launch", help="start the graph (simulators, sequencer, recorder, identification)")
    _campaign_options(p)
    p.set_defaults(run=launch, timeout=None)  # runs until Ctrl-C

    p = commands.add_parser("replay", help="replay a bag onto the graph, with its original timing")
    p.add_argument("bag", type=Path, help="bag directory")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    p.add_argument("--topics", nargs="+", help="replay only these topics")
    p.add_argument("--domain-id", type=int, help="ROS domain to replay onto (default: ROS_DOMAIN_ID)")
    p.add_argument("--wait-for-subscribers", type=float, default=0.0,
                   help="wait up to this many seconds for subscribers before playing")  # fmt: skip
    p.set_defaults(run=replay)
