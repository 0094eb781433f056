"""`scara-cpa check-drift`: a few poses measured on the simulated robot against its latest calibration."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.cli.campaign_nodes import campaign_nodes, simulated_truth
from scara_cpa_ros.cli.campaign_options import CampaignFiles, CampaignOptions, check_graph_options
from scara_cpa_ros.cli.campaign_session import CampaignSession, setting_up
from scara_cpa_ros.cli.graph_commands import graph_options
from scara_cpa_ros.cli.registry_commands import (
    add_registry_option,
    calibrations_of,
    iso_date,
    open_registry,
    robot_serial,
    simulated_serial,
)
from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.drift import FALSE_ALARM, MAX_POSES, POSES, DriftReport, drift_check, drift_poses, usable_for_drift
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.files import load_yaml, write_outputs
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.registry import DriftCheckEntry
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.robot.scara_size import geometry_problem
from scara_cpa_ros.sequencing import Plan, plan_document
from scara_cpa_ros.units import PARAMETER_DISPLAY, describe_joint_value

NOISE_SEED = 1_000_000
"""The check's noise is drawn from seed + this: the robot of --seed N, but not the noise of its campaign."""
MAX_SIM_DRIFT = 0.01
"""The largest change --sim-drift takes (m, rad, or a direction cosine's)."""


def _sim_drift(given: list[str], truth: VectorModel) -> dict[str, float]:
    """NAME=VALUE changes of the true geometry (SI), each refused in one line."""
    changes: dict[str, float] = {}
    for item in given:
        name, _, value = item.partition("=")
        if name not in truth.parameters:
            raise ScaraCpaError(f"--sim-drift {item!r}: give NAME=VALUE with NAME one of {', '.join(truth.parameters)}")
        try:
            change = float(value)
        except ValueError:
            raise ScaraCpaError(f"--sim-drift {item!r}: VALUE is not a number (SI: m, rad)") from None
        if not (math.isfinite(change) and abs(change) <= MAX_SIM_DRIFT):
            raise ScaraCpaError(f"--sim-drift {item!r}: give a change of at most {MAX_SIM_DRIFT:g} (SI: m, rad)")
        changes[name] = changes.get(name, 0.0) + change
    return changes


def _drifted(truth: VectorModel, changes: dict[str, float]) -> VectorModel:
    drifted = truth.with_parameters(**{name: truth.parameters[name] + v for name, v in changes.items()})
    problem = geometry_problem(drifted.parameters, drifted.joint_types)
    if problem:
        raise ScaraCpaError(f"--sim-drift: the drifted robot is no SCARA ({problem}): give a smaller change")
    return drifted


def _check(args: argparse.Namespace) -> None:
    check_graph_options(args)
    if not (math.isfinite(args.false_alarm) and 0 < args.false_alarm < 0.5):
        raise ScaraCpaError(f"--false-alarm {args.false_alarm:g}: give a probability in (0, 0.5), e.g. 0.01")
    if not 1 <= args.poses <= MAX_POSES:
        raise ScaraCpaError(f"--poses {args.poses}: give 1 to {MAX_POSES} poses")


def _measure(session: CampaignSession, nodes: list[tuple[str, Any]]) -> PointSet:
    """Every pose of the plan measured by the session's graph of `nodes` (as a campaign's stops): its K points."""
    options = session.options
    with session.running(nodes):
        session.run_until_measured(time.monotonic() + options.timeout_s)
    points = read_campaign(options.files.bag).points
    if len(points.sweep) != len(options.plan):
        raise ScaraCpaError(f"{options.files.bag}: {len(points.sweep)} of the {len(options.plan)} poses measured")
    return points


def _print_report(report: DriftReport, joint_types: tuple[str, ...]) -> None:
    for k, (q, deviation) in enumerate(zip(report.q, report.deviations_m, strict=True), start=1):
        where = ", ".join(describe_joint_value(v, t) for v, t in zip(q, joint_types, strict=True))
        print(f"  pose {k}: ({where}): {deviation * 1e3:.4f} mm from the prediction")
    largest = int(np.argmax(report.deviations_m))
    print(f"chi-square {report.statistic:.1f} on {report.dof} degrees of freedom; threshold {report.threshold:.1f} "
          f"at a {report.false_alarm:.0%} false-alarm rate (p = {report.p_value:.3g}); noise {report.noise_m * 1e3:.4f}"
          " mm per coordinate")  # fmt: skip
    print(f"largest deviation: {report.deviations_m[largest] * 1e3:.4f} mm, at pose {largest + 1}")
    suspects = []
    for suspect in report.suspects:
        unit, scale = PARAMETER_DISPLAY[suspect.unit]
        shown = "" if unit == "-" else f" {unit}"  # a direction cosine has none
        suspects.append(
            f"{suspect.name} {suspect.change * scale:+.4g}{shown} ({abs(suspect.change) / suspect.std:.1f} std)"
        )
    print(f"most likely moved (each alone would explain the most): {', '.join(suspects)}")


def check_drift(args: argparse.Namespace) -> int:
    _check(args)
    with setting_up():
        if args.name is not None:
            CampaignFiles.named(args.bag_directory, args.name)  # refused before the registry is opened
        robot_path = args.robot or shipped_robot_file(("revolute", "revolute"))
        robot = read_robot(robot_path)
        serial = simulated_serial(robot_serial(robot, robot_path), args.seed)
        truth = simulated_truth(robot, robot_path, np.random.default_rng(args.seed))
        changes = _sim_drift(args.sim_drift, truth)
        truth = _drifted(truth, changes)
        with open_registry(args.registry) as registry:
            latest = calibrations_of(registry, serial)[-1]
        where = f"calibration #{latest.id} of robot {serial}"
        document = decode_calibration(load_yaml(latest.document), where)
        usable_for_drift(document, where)
        q = drift_poses(document, robot, args.poses)
        plan = Plan(robot.joint_types, np.ones(len(q), dtype=int), q)
        options = CampaignOptions.measuring(args, Path(), plan, (robot, robot_path), None, "vector", "drift")
        plan_path = options.files.logs / "drift_plan.yaml"
        options = dataclasses.replace(options, plan_path=plan_path, seed=(args.seed + NOISE_SEED) % 2**31)
        options.files.logs.mkdir(parents=True)
        write_outputs([(plan_path, yaml.safe_dump(plan_document(plan, robot.joint_names), sort_keys=False))])
        drift = ", ".join(f"{name} {v:+g}" for name, v in changes.items()) or "none"
        print(f"drift check of robot {serial} against its calibration #{latest.id} ({iso_date(latest.date_ns)}, "
              f"campaign {latest.campaign_id or '(from a CSV)'}): {len(q)} poses on ROS domain {options.domain}; the "
              f"simulated robot's drift: {drift}")  # fmt: skip
        nodes = [(name, p) for name, p in campaign_nodes(options, truth) if name != "identification"]
        started = time.monotonic()
        session = CampaignSession(options)
    measured = _measure(session, nodes)
    report = drift_check(
        document, q, measured.p_tracker, where, args.false_alarm, direction=measured.directions, travel=measured.travel
    )
    _print_report(report, robot.joint_types)
    entry = DriftCheckEntry(
        serial, latest.id, time.time_ns(), report.changed, report.statistic, report.threshold, report.false_alarm,
        len(q), float(report.deviations_m.max()),
        json.dumps({**report.encode(), "bag": str(options.files.bag.resolve()), "sim_drift": changes}),
    )  # fmt: skip
    with open_registry(args.registry) as registry:
        check_id = registry.record_drift_check(entry)
    verdict = "CHANGED: recalibrate" if report.changed else "unchanged"
    print(f"verdict: {verdict} (drift check #{check_id} recorded; bag {options.files.bag}; "
          f"{time.monotonic() - started:.1f} s)")  # fmt: skip
    return 1 if report.changed else 0


def add_commands(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "check-drift",
        help="is the robot still what its latest calibration says? K poses measured, a chi-square test; exit 0 "
        "unchanged, 1 changed, 2 error",
    )
    graph_options(p, "the shipped paper robot")
    p.add_argument("--poses", type=int, default=POSES, help=f"poses to measure (default {POSES})")
    p.add_argument("--false-alarm", type=float, default=FALSE_ALARM,
                   help=f"the chance of calling an unchanged robot changed (default {FALSE_ALARM:g})")  # fmt: skip
    p.add_argument("--sim-drift", action="append", default=[], metavar="NAME=VALUE",
                   help="change the simulated robot's true geometry (SI, a vector-model parameter; repeatable), "
                        "e.g. a2=0.00005 for a link 0.05 mm longer")  # fmt: skip
    p.add_argument("--timeout", type=float, help="give up after this many seconds (default: twice the estimate "
                                                 "and a minute)")  # fmt: skip
    add_registry_option(p)
    p.set_defaults(run=check_drift)
