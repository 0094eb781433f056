"""`scara-cpa identify`, `predict` and `compare`: a calibration from points, and what it predicts."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.cli.bars import WorkBar
from scara_cpa_ros.cli.tables import comparison_table, identification_report, monte_carlo_table
from scara_cpa_ros.data.points import merge_repeats
from scara_cpa_ros.data.points_csv import check_joint_types, read_joints_csv, read_points_csv, write_positions_csv
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.files import check_output
from scara_cpa_ros.identification.calibration_document import CalibrationDocument, MonteCarloRecord, QuarantinedPoint
from scara_cpa_ros.identification.calibration_file import no_covariance, read_calibration_document, write_calibration
from scara_cpa_ros.identification.identify import METHODS, identify
from scara_cpa_ros.identification.monte_carlo import MAX_RUNS, TrackerMpe, check_request, monte_carlo
from scara_cpa_ros.identification.quarantine import identify_with_joint_errors, joint_error_order
from scara_cpa_ros.identification.residuals import prediction_errors
from scara_cpa_ros.identification.uncertainty import position_std

PROG = "scara-cpa"


class _Renamed(argparse.Action):
    """An option of an earlier version, refused in one line that names its new name."""

    def __call__(self, parser: argparse.ArgumentParser, *_args: object, **_kwargs: object) -> None:
        parser.error(f"{self.option_strings[0]} is now {self.default}: give {self.default} {'|'.join(METHODS)}")


def add_method_option(p: argparse.ArgumentParser, what: str) -> None:
    """--method: the identification method (`what` says whose); --model, its name until 2026-12, refused."""
    p.add_argument("--method", choices=METHODS, default="vector", help=f"{what} (default: vector)")
    p.add_argument("--model", action=_Renamed, default="--method", help=argparse.SUPPRESS)


def _positive(value: float, flag: str, least: float = 1e-9) -> float:
    if not np.isfinite(value) or value < least:
        raise ScaraCpaError(f"{flag} {value:g}: give a finite value of at least {least:g} (mm)")
    return value


def identify_points(args: argparse.Namespace) -> None:
    constant_mm = _positive(args.mpe_mm, "--mpe-mm")
    noise = TrackerMpe(constant_mm * 1e-3, _positive(args.mpe_mm_per_m, "--mpe-mm-per-m", 0) * 1e-3)
    if args.monte_carlo is not None:
        check_request(args.monte_carlo, args.method)  # before the identification, not after
    if args.seed < 0:
        raise ScaraCpaError(f"--seed {args.seed}: give a seed of 0 or more")
    inputs = list(args.points.iterdir()) if args.points.is_dir() else [args.points]
    if args.output:
        check_output(args.output, inputs, args.force)  # before the identification, not after
    stamps: list[int] | None = None  # a bag's points are named by stamp, a CSV's by line
    campaign_id = None
    if args.points.is_dir():
        campaign = read_campaign(args.points)
        points, stamps, notes = campaign.points, campaign.stamps, list(campaign.set_aside)
        campaign_id = campaign.campaign_id
    else:
        points, notes = merge_repeats(read_points_csv(args.points))
    outcome = identify_with_joint_errors(points, args.method, joint_error_order(args.joint_errors, "--joint-errors"))
    result = outcome.required()
    quarantined = [QuarantinedPoint.of(q, stamps) for q in outcome.quarantined]
    document = CalibrationDocument.of(result, str(args.points), quarantined, notes, campaign_id)
    if args.monte_carlo is not None:
        kept = points.select(np.isin(points.rows, [q.row for q in outcome.quarantined], invert=True))
        bar = WorkBar("monte carlo", args.monte_carlo, "runs")
        try:
            spread = monte_carlo(result, kept, args.monte_carlo, noise, np.random.default_rng(args.seed),
                                 bar.update)  # fmt: skip
        finally:
            bar.close()
        document = document.with_monte_carlo(MonteCarloRecord(spread, noise, args.seed))
    if args.output:
        write_calibration(args.output, document, overwrite=args.force, inputs=inputs)
    # Said only once a calibration is there (written, if asked): a refused input or output gets its one line.
    quarantine_lines = [f"{q.where} (sweep {q.sweep}) set aside: {q.reason}" for q in quarantined]
    for warning in [*quarantine_lines, *document.warnings]:
        sys.stderr.write(f"{PROG}: warning: {warning}\n")
    if args.json:
        print(json.dumps(document.encode(), indent=2))
    else:
        print(identification_report(result, str(args.points)))
        if document.monte_carlo is not None:
            print(monte_carlo_table(document.monte_carlo))
        if args.output:
            print(f"calibration written to {args.output}")


def predict(args: argparse.Namespace) -> None:
    document = read_calibration_document(args.calibration)
    model, covariance = document.model, document.covariance
    q, types, _, direction = read_joints_csv(args.joints)
    check_joint_types(model.joint_types, types, args.joints)
    if covariance is None:
        sys.stderr.write(f"{PROG}: warning: {no_covariance(args.calibration)}\n")
    u = position_std(model, covariance, q, direction=direction) if covariance is not None else None
    write_positions_csv(sys.stdout, model.target_in_tracker(model.approached(q, direction)), u)


def compare(args: argparse.Namespace) -> None:
    points = read_points_csv(args.points)
    validation = read_points_csv(args.validation, with_sweeps=False)
    check_joint_types(points.joint_types, validation.joint_types, args.validation)
    errors = {method: prediction_errors(identify(points, method).model, validation) for method in METHODS}
    print(f"identified on {args.points} ({len(points)} points), errors on {args.validation} ({len(validation)} points)")
    print(comparison_table(errors))


def add_commands(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("identify", help="identify a calibration from a points CSV or a campaign bag")
    p.add_argument("points", type=Path, help="CSV (sweep,q1_deg,q2_deg,...,x_mm,y_mm,z_mm) or a bag directory")
    add_method_option(p, "identification method")
    p.add_argument("--joint-errors", default="auto", metavar="none|auto|K",
                   help="fit each revolute joint's transmission error, harmonics 1 to K of its angle, and from sweeps "
                        "at two speeds its lost motion (vector model; default auto: the orders the data support; none: "
                        "geometry only)")  # fmt: skip
    p.add_argument("--output", type=Path, help="write the calibration YAML (SI) here")
    p.add_argument("--force", action="store_true", help="replace an existing --output file")
    p.add_argument("--json", action="store_true", help="print the calibration as one JSON object")
    p.add_argument("--monte-carlo", type=int, metavar="N",
                   help=f"N re-identifications of the points re-measured with the tracker noise model "
                        f"(2 to {MAX_RUNS})")  # fmt: skip
    p.add_argument("--mpe-mm", type=float, default=0.015,
                   help="tracker MPE, constant part, mm (95 %% bound per coordinate; default 0.015)")  # fmt: skip
    p.add_argument("--mpe-mm-per-m", type=float, default=0.006,
                   help="tracker MPE, part per metre of distance to the tracker, mm/m (default 0.006)")  # fmt: skip
    p.add_argument("--seed", type=int, default=1, help="random seed of the Monte Carlo noise (default 1)")
    p.set_defaults(run=identify_points)

    p = commands.add_parser("predict", help="predict target positions for joint values")
    p.add_argument("calibration", type=Path, help="calibration YAML from identify --output")
    p.add_argument("joints", type=Path, help="CSV with q1_deg,q2_deg,... (other columns ignored)")
    p.set_defaults(run=predict)

    p = commands.add_parser("compare", help="identify by every method, then compare them on validation points")
    p.add_argument("points", type=Path, help="identification points CSV")
    p.add_argument("validation", type=Path, help="validation points CSV (q and x, y, z columns)")
    p.set_defaults(run=compare)
