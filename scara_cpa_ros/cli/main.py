"""The `scara-cpa` command: identify, predict, compare, compensate, simulate, demo, and the graph and bag tools."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import NoReturn

import numpy as np

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.cli import (
    bag_commands,
    check_commands,
    compensation_commands,
    graph_commands,
    plan_commands,
    report_commands,
    urdf_commands,
)
from scara_cpa_ros.cli.report import comparison_table, identification_report, monte_carlo_table, parameter_table
from scara_cpa_ros.data.points import merge_repeats
from scara_cpa_ros.data.points_csv import (
    check_joint_types,
    points_csv_text,
    read_joints_csv,
    read_points_csv,
    write_positions_csv,
)
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.files import check_output, write_outputs
from scara_cpa_ros.identification.adjustment import express_in_gauge_of
from scara_cpa_ros.identification.calibration_file import (
    calibration_document,
    no_covariance,
    read_calibration_covariance,
    write_calibration,
)
from scara_cpa_ros.identification.identify import METHODS, identify
from scara_cpa_ros.identification.monte_carlo import TrackerMpe, check_request, monte_carlo, monte_carlo_field
from scara_cpa_ros.identification.quarantine import identify_robustly
from scara_cpa_ros.identification.residuals import prediction_errors
from scara_cpa_ros.identification.uncertainty import position_std
from scara_cpa_ros.model.vector_model import joint_code
from scara_cpa_ros.paper import appendix_a_points
from scara_cpa_ros.robot.robot_file import robot_for_joints
from scara_cpa_ros.sequencing.feasibility import check_plan_fits
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan, read_plan
from scara_cpa_ros.sim.campaign import defective, four_axis_truth, paper_truth, simulate_campaign, validation_plan

PROG = "scara-cpa"
_ROBOTS = {"paper": (paper_truth, paper_plan), "four-axis": (four_axis_truth, four_axis_plan)}


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(2)


def _identify(args: argparse.Namespace) -> None:
    constant_mm = _positive(args.mpe_mm, "--mpe-mm")
    noise = TrackerMpe(constant_mm * 1e-3, _positive(args.mpe_mm_per_m, "--mpe-mm-per-m", 0) * 1e-3)
    if args.monte_carlo is not None:
        check_request(args.monte_carlo, args.model)  # before the identification, not after
    if args.seed < 0:
        raise ScaraCpaError(f"--seed {args.seed}: give a seed of 0 or more")
    stamps: list[int] | None = None  # a bag's points are named by stamp, a CSV's by line
    if args.points.is_dir():
        campaign = read_campaign(args.points)
        points, stamps, notes = campaign.points, campaign.tied.paired_stamps, list(campaign.rejected)
    else:
        points, notes = merge_repeats(read_points_csv(args.points))
    outcome = identify_robustly(points, args.model)
    if outcome.identification is None:
        first = f" ({len(outcome.set_aside)} points were set aside first)" if outcome.set_aside else ""
        raise ScaraCpaError(f"{outcome.failure}{first}")
    result = outcome.identification
    quarantined, set_aside = [], []
    for s in outcome.set_aside:
        where = {"stamp_ns": stamps[s.row - 1]} if stamps else {"line": s.row}
        quarantined.append({**where, "sweep": s.sweep, "residual_m": s.residual_m, "reason": s.reason})
        named = f"the point stamped {stamps[s.row - 1]} ns" if stamps else f"line {s.row}"
        set_aside.append(f"{named} (sweep {s.sweep}) set aside: {s.reason}")
    document = calibration_document(result, str(args.points), quarantined, notes)
    spread = None
    if args.monte_carlo is not None:
        kept = points.select(np.isin(points.rows, [s.row for s in outcome.set_aside], invert=True))
        spread = monte_carlo(result, kept, args.monte_carlo, noise, np.random.default_rng(args.seed))
        document["monte_carlo"] = monte_carlo_field(spread, noise, args.seed)
    # Said only once a calibration comes: a refused input gets its one line.
    for warning in [*set_aside, *document["warnings"]]:
        sys.stderr.write(f"{PROG}: warning: {warning}\n")
    if args.output:
        inputs = list(args.points.iterdir()) if args.points.is_dir() else [args.points]
        write_calibration(args.output, document, overwrite=args.force, inputs=inputs)
    if args.json:
        print(json.dumps(document, indent=2))
    else:
        print(identification_report(result, str(args.points)))
        if spread is not None:
            print(monte_carlo_table(spread, document["monte_carlo"]["noise"]))
        if args.output:
            print(f"calibration written to {args.output}")


def _positive(value: float, flag: str, least: float = 1e-9) -> float:
    if not np.isfinite(value) or value < least:
        raise ScaraCpaError(f"{flag} {value:g}: give a finite value of at least {least:g} (mm)")
    return value


def _predict(args: argparse.Namespace) -> None:
    model, covariance = read_calibration_covariance(args.calibration)
    q, types, _ = read_joints_csv(args.joints)
    check_joint_types(model.joint_types, types, args.joints)
    if covariance is None:
        sys.stderr.write(f"{PROG}: warning: {no_covariance(args.calibration)}\n")
    u = position_std(model, covariance, q) if covariance is not None else None
    write_positions_csv(sys.stdout, model.target_in_tracker(q), u)


def _compare(args: argparse.Namespace) -> None:
    points = read_points_csv(args.points)
    validation = read_points_csv(args.validation, with_sweeps=False)
    check_joint_types(points.joint_types, validation.joint_types, args.validation)
    errors = {method: prediction_errors(identify(points, method).model, validation) for method in METHODS}
    print(f"identified on {args.points} ({len(points)} points), errors on {args.validation} ({len(validation)} points)")
    print(comparison_table(errors))


def _simulate(args: argparse.Namespace) -> None:
    if args.seed < 0:
        raise ScaraCpaError(f"--seed {args.seed}: give a seed of 0 or more")
    robot = args.robot or "paper"
    plan = _ROBOTS[robot][1]()
    if args.plan:
        plan, names = read_plan(args.plan)
        code = joint_code(plan.joint_types)
        by_code = {joint_code(plan_of().joint_types): name for name, (_, plan_of) in _ROBOTS.items()}
        if code not in by_code or (args.robot and by_code[code] != args.robot):
            robots = ", ".join(f"{name} ({c})" for c, name in by_code.items())
            raise ScaraCpaError(
                f"{args.plan}: a {code} plan; the simulated robots are {robots}: give a plan for one of them "
                "(and the matching --robot)"
            )
        robot = by_code[code]
        described, _ = robot_for_joints(plan.joint_types, None, f"the plan {args.plan}")
        check_plan_fits(plan, names, described, args.plan)
    rng = np.random.default_rng(args.seed)
    truth = defective(_ROBOTS[robot][0](), rng)
    if args.validation_count < 1:
        raise ScaraCpaError(f"--validation-count {args.validation_count}: give a count of at least 1")
    outputs = [args.output, *([args.validation] if args.validation else [])]
    for path in outputs:
        check_output(path, force=args.force)  # before the work, not after
    points = simulate_campaign(truth, plan, rng)
    validation = simulate_campaign(truth, validation_plan(plan, args.validation_count, rng), rng)
    texts = [points_csv_text(points), *([points_csv_text(validation)] if args.validation else [])]
    write_outputs(list(zip(outputs, texts, strict=True)), force=args.force)
    print(f"simulated {len(points)} points of a {robot} robot (seed {args.seed}) into {args.output}")


def _demo(args: argparse.Namespace) -> None:
    if args.seed < 0:
        raise ScaraCpaError(f"--seed {args.seed}: give a seed of 0 or more")
    paper = appendix_a_points()
    print("== the paper's Appendix A points: Table 2 by CPA, then the vector model")
    for method in ("cpa", "vector"):
        print(identification_report(identify(read_points_csv(paper), method), "the paper's Appendix A"))
        print()
    rng = np.random.default_rng(args.seed)
    truth = defective(paper_truth(), rng)
    plan = paper_plan()
    points = simulate_campaign(truth, plan, rng)
    result = identify(points, "vector")
    check = validation_plan(plan, 500, rng)
    print(f"== a simulated campaign (seed {args.seed}): {len(points)} points of the paper's plan on a defective robot")
    print(parameter_table(result.model, result.std, express_in_gauge_of(truth, result.model, check.q)))
    measured = simulate_campaign(truth, check, rng)
    print(f"prediction errors at {len(check)} random validation poses, against simulated tracker readings:")
    print(comparison_table({m: prediction_errors(identify(points, m).model, measured) for m in METHODS}))
    errors = np.linalg.norm(result.model.target_in_tracker(check.q) - truth.target_in_tracker(check.q), axis=1)
    print(f"vector model against the true robot: mean {errors.mean() * 1e3:.4f} mm, max {errors.max() * 1e3:.4f} mm")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="Identify a SCARA's geometric defects from laser-tracker points (CPA).")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = commands.add_parser("identify", help="identify a model from a points CSV or a campaign bag")
    p.add_argument("points", type=Path, help="CSV (sweep,q1_deg,q2_deg,...,x_mm,y_mm,z_mm) or a bag directory")
    p.add_argument("--model", choices=METHODS, default="vector", help="model to identify (default: vector)")
    p.add_argument("--output", type=Path, help="write the calibration YAML (SI) here")
    p.add_argument("--force", action="store_true", help="replace an existing --output file")
    p.add_argument("--json", action="store_true", help="print the calibration as one JSON object")
    p.add_argument("--monte-carlo", type=int, metavar="N",
                   help="N re-identifications of the points re-measured with the tracker noise model")  # fmt: skip
    p.add_argument("--mpe-mm", type=float, default=0.015,
                   help="tracker MPE, constant part, mm (95 %% bound per coordinate; default 0.015)")  # fmt: skip
    p.add_argument("--mpe-mm-per-m", type=float, default=0.006,
                   help="tracker MPE, part per metre of distance to the tracker, mm/m (default 0.006)")  # fmt: skip
    p.add_argument("--seed", type=int, default=1, help="random seed of the Monte Carlo noise (default 1)")
    p.set_defaults(run=_identify)

    p = commands.add_parser("predict", help="predict target positions for joint values")
    p.add_argument("calibration", type=Path, help="calibration YAML from identify --output")
    p.add_argument("joints", type=Path, help="CSV with q1_deg,q2_deg,... (other columns ignored)")
    p.set_defaults(run=_predict)

    p = commands.add_parser("compare", help="identify every model, then compare them on validation points")
    p.add_argument("points", type=Path, help="identification points CSV")
    p.add_argument("validation", type=Path, help="validation points CSV (q and x, y, z columns)")
    p.set_defaults(run=_compare)

    p = commands.add_parser("simulate", help="write the points of a simulated campaign on a defective robot")
    p.add_argument("output", type=Path, help="points CSV to write")
    p.add_argument("--robot", choices=sorted(_ROBOTS), help="robot and plan (default: paper, or the --plan's robot)")
    p.add_argument(
        "--plan", type=Path, help="plan YAML to simulate (e.g. from scara-cpa plan) instead of the robot's own"
    )
    p.add_argument("--seed", type=int, default=1, help="random seed of defects and noise")
    p.add_argument("--validation", type=Path, help="also write random validation poses' points here")
    p.add_argument("--validation-count", type=int, default=50, help="number of validation points")
    p.add_argument("--force", action="store_true", help="replace existing files")
    p.set_defaults(run=_simulate)

    p = commands.add_parser("demo", help="the paper's data and a simulated campaign, identified and checked")
    p.add_argument("--seed", type=int, default=1, help="random seed of the simulated robot's defects and noise")
    p.set_defaults(run=_demo)
    graph_commands.add_commands(commands)
    bag_commands.add_commands(commands, _Parser)
    urdf_commands.add_commands(commands)
    compensation_commands.add_commands(commands)
    check_commands.add_commands(commands)
    report_commands.add_commands(commands)
    plan_commands.add_commands(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        code = args.run(args)
    except ScaraCpaError as error:
        sys.stderr.write(f"{PROG}: error: {error}\n")
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0
    return int(code or 0)


if __name__ == "__main__":
    sys.exit(main())
