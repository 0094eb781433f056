"""`scara-cpa plan`: a campaign designed for a robot, or an existing plan evaluated, before anything is measured."""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from scara_cpa_ros.cli.bars import WorkBar
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.files import check_output, write_outputs
from scara_cpa_ros.identification.uncertainty import component_unit
from scara_cpa_ros.model.vector_model import REVOLUTE
from scara_cpa_ros.planning.design import (
    SWEEPS_PER_RANGE,
    DesignedSweep,
    Spacing,
    continuous_sweeps,
    design,
    designed_plan,
    plan_text,
    reversal_test_sweeps,
)
from scara_cpa_ros.planning.observability import DEFAULT_NOISE_M, PlanEvaluator, PlanFigures, check_identifiable
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.robot.robot_file import read_robot
from scara_cpa_ros.sequencing.feasibility import check_plan_fits
from scara_cpa_ros.sequencing.plan import STREAM_RATE_HZ, ContinuousSweep
from scara_cpa_ros.sequencing.plan_file import MAX_STOPS, read_plan
from scara_cpa_ros.units import PARAMETER_DISPLAY, describe_joint_value

MAX_SWEEPS_PER_RANGE = 50
"""Sweeps of a range at most: beyond, the rest errors are averaged far below the tracker's noise."""


def figures_document(figures: PlanFigures, noise_m: float) -> dict[str, Any]:
    """The figures as --json prints them: SI std, mm position uncertainties."""
    return {
        "stops": figures.stops,
        "noise_mm": noise_m * 1e3,
        "predicted_std": figures.predicted_std,
        "condition_number": figures.condition_number,
        "position_u_max_mm": figures.position_u_max_m * 1e3,
        "position_u_mean_mm": figures.position_u_mean_m * 1e3,
        "lost_motion_identifiable": figures.lost_motion_identifiable,
        "reversal_tested": list(figures.reversal_tested),
    }


def figures_text(figures: PlanFigures, noise_m: float) -> str:
    lines = [
        f"{figures.stops} measurements (stops, and readings of continuous sweeps at {STREAM_RATE_HZ:g} Hz), tracker "
        f"noise {noise_m * 1e3:g} mm per coordinate (1 std)",
        f"condition number {figures.condition_number:.1f}",
        f"predicted position uncertainty over the joint ranges (k = 1): worst {figures.position_u_max_m * 1e3:.4f} mm,"
        f" mean {figures.position_u_mean_m * 1e3:.4f} mm",
    ]
    if figures.lost_motion_identifiable is not None:
        lines.append(
            "joint errors: lost motion told from the clock offset (a joint swept at two speeds)"
            if figures.lost_motion_identifiable
            else "joint errors: lost motion confounded with the clock offset (every joint swept at one speed): "
            "identify --joint-errors refuses it; design with --two-speeds"
        )
        tested, joints = (
            ", ".join(map(str, figures.reversal_tested)),
            "joints" if len(figures.reversal_tested) > 1 else "joint",
        )
        lines.append(
            f"joint errors: a reversal test of {joints} {tested}, for the lost motion's take-up travel (identified "
            "where it tells it from a step)"
            if tested
            else "joint errors: no reversal test, the lost motion's take-up travel will be a step: design with "
            "--reversal-test, or add stops 0.02-0.7 deg back from a pose approached over 1 deg "
            "(paper_joint_errors_plan.yaml)"
        )
    lines.append(f"{'parameter':<10} {'unit':<4} {'predicted std':>14}")
    for name, std in figures.predicted_std.items():
        unit, scale = PARAMETER_DISPLAY[component_unit(name)]
        lines.append(f"{name:<10} {unit:<4} {std * scale:>14.9f}")
    return "\n".join(lines)


def plan(args: argparse.Namespace) -> None:
    if not np.isfinite(args.noise_mm) or not 1e-6 <= args.noise_mm <= 10.0:
        raise ScaraCpaError(f"--noise-mm {args.noise_mm:g}: give a tracker noise of 1e-6 to 10 mm per coordinate")
    robot = read_robot(args.robot)
    evaluator = PlanEvaluator(robot, args.noise_mm * 1e-3)
    if args.evaluate:
        if args.output:
            raise ScaraCpaError("--evaluate reads a plan and writes none: leave out -o")
        given, names = read_plan(args.evaluate)
        check_plan_fits(given, names, robot, args.evaluate)
        check_identifiable(given, robot, args.evaluate)
        figures = evaluator.figures(given)
        if args.json:
            print(json.dumps(figures_document(figures, evaluator.noise_m), indent=2))
        else:
            print(f"plan {args.evaluate} on the robot {robot.name}:\n" + figures_text(figures, evaluator.noise_m))
        return
    if args.output is None:
        raise ScaraCpaError("give -o PLAN.yaml for the designed plan (or --evaluate PLAN.yaml to evaluate one)")
    stops = args.stops if args.stops is not None else 28 * len(robot.joints)
    if not 1 <= stops <= MAX_STOPS:
        raise ScaraCpaError(f"--stops {stops}: give 1 to {MAX_STOPS} stops")
    if (
        not (np.isfinite(args.min_spacing_deg) and np.isfinite(args.min_spacing_mm))
        or min(args.min_spacing_deg, args.min_spacing_mm) <= 0
    ):
        raise ScaraCpaError("--min-spacing-deg and --min-spacing-mm must be positive")
    speeds = _continuous_speeds(args, robot) if args.continuous else None
    if args.sweeps is not None and (speeds is None or not 1 <= args.sweeps <= MAX_SWEEPS_PER_RANGE):
        raise ScaraCpaError(
            f"--sweeps {args.sweeps}: give 1 to {MAX_SWEEPS_PER_RANGE} sweeps a range, with --continuous"
        )
    if args.two_speeds and (speeds is None or (args.sweeps or SWEEPS_PER_RANGE) < 2):
        raise ScaraCpaError("--two-speeds: give it with --continuous, and at least --sweeps 2")
    if args.reversal_test and speeds is None:
        raise ScaraCpaError("--reversal-test: give it with --continuous (the lost motion is identified from sweeps)")
    check_output(args.output, force=args.force)
    started = time.monotonic()
    spacing = Spacing(np.deg2rad(args.min_spacing_deg), args.min_spacing_mm * 1e-3)
    bar = WorkBar(f"designing a plan of {stops} stops", 0, "plan evaluations at most")
    try:
        sweeps = design(robot, evaluator, stops, spacing, progress=bar.update)
    finally:
        bar.close()
    designed = designed_plan(robot.joint_types, sweeps)
    written: Sequence[DesignedSweep | ContinuousSweep] = sweeps
    how = ""
    if speeds is not None:
        # The stops' ranges and homes, found by the same criterion, swept continuously both ways; first, where
        # asked, a reversal test of each revolute joint in its range.
        times = SWEEPS_PER_RANGE if args.sweeps is None else args.sweeps
        continuous = continuous_sweeps(robot, sweeps, speeds, times, args.two_speeds)
        tests = reversal_test_sweeps(robot, sweeps) if args.reversal_test else []
        designed = replace(designed_plan(robot.joint_types, tests), continuous=continuous)
        written = [*tests, *continuous]
        how = f", the ranges of {stops} stops swept continuously both ways, {times} times each"
        how += " (half at half the speed)" if args.two_speeds else ""
        how += f", after a reversal test of each revolute joint ({len(designed)} stops)" if tests else ""
    figures = evaluator.figures(designed)
    header = (
        f"Designed by scara-cpa plan for the robot {robot.name} ({args.robot}){how} in "
        f"{time.monotonic() - started:.1f} s:\n" + figures_text(figures, evaluator.noise_m)
    )
    write_outputs([(args.output, plan_text(robot, written, header))], [args.robot], force=args.force)
    if args.json:
        print(json.dumps({**figures_document(figures, evaluator.noise_m), "plan": str(args.output)}, indent=2))
    else:
        print(header + f"\nplan written to {args.output}")


def _continuous_speeds(args: argparse.Namespace, robot: RobotDescription) -> np.ndarray:
    """Each joint's sweep speed (SI) from --speed-deg-s and --speed-mm-s, refused beyond its velocity limit."""
    speeds = np.array([np.deg2rad(args.speed_deg_s) if j.type == REVOLUTE else args.speed_mm_s * 1e-3
                       for j in robot.joints])  # fmt: skip
    for joint, speed in zip(robot.joints, speeds, strict=True):
        option = "--speed-deg-s" if joint.type == REVOLUTE else "--speed-mm-s"
        if not (np.isfinite(speed) and 0 < speed <= joint.velocity):
            raise ScaraCpaError(
                f"{option} {describe_joint_value(float(speed), joint.type)}/s: give a positive speed within "
                f"{joint.name}'s limit, {describe_joint_value(joint.velocity, joint.type)}/s"
            )
    return speeds


def add_commands(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("plan", help="design a campaign plan for a robot, or evaluate one, before measuring")
    p.add_argument("robot", type=Path, help="robot description YAML (joint limits, nominal geometry)")
    p.add_argument("-o", "--output", type=Path, help="plan YAML to write")
    p.add_argument("--evaluate", type=Path, metavar="PLAN", help="evaluate this plan instead of designing one")
    p.add_argument("--stops", type=int,
                   help=f"measurements in all, repeats included (default 28 a joint, at most {MAX_STOPS})")  # fmt: skip
    p.add_argument("--noise-mm", type=float, default=DEFAULT_NOISE_M * 1e3,
                   help=f"tracker noise per coordinate, 1 std, mm (default {DEFAULT_NOISE_M * 1e3:g})")  # fmt: skip
    p.add_argument("--min-spacing-deg", type=float, default=1.0, help="least step between revolute stops, deg")
    p.add_argument("--min-spacing-mm", type=float, default=1.0, help="least step between prismatic stops, mm")
    p.add_argument("--continuous", action="store_true",
                   help="sweep each designed range continuously, both ways, the tracker streaming")  # fmt: skip
    p.add_argument("--speed-deg-s", type=float, default=60.0,
                   help="with --continuous: a revolute joint's speed, deg/s (default 60)")  # fmt: skip
    p.add_argument("--speed-mm-s", type=float, default=50.0,
                   help="with --continuous: a prismatic joint's speed, mm/s (default 50)")  # fmt: skip
    p.add_argument("--two-speeds", action="store_true",
                   help="with --continuous: sweep each range half of the times at the speed, half at half of "
                        "it, so that identify --joint-errors tells each joint's lost motion from the clock "
                        "offset")  # fmt: skip
    p.add_argument("--reversal-test", action="store_true",
                   help="with --continuous: first, a reversal test of each revolute joint at two poses of its "
                        "range (each approached over 2 deg from below, then stops 0.02-0.7 deg back from it; the "
                        "same from above), so that identify --joint-errors tells its lost motion's take-up "
                        "travel")  # fmt: skip
    p.add_argument("--sweeps", type=int,
                   help=f"with --continuous: how many times each range is swept, each time approached afresh "
                        f"(default {SWEEPS_PER_RANGE})")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.set_defaults(run=plan)
