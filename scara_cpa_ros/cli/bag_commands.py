"""`scara-cpa bag info|recover|from-csv` and `scara-cpa export`: bags as a ROS user handles them."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from scara_cpa_ros.bag.campaign import read_campaign, write_campaign_bag
from scara_cpa_ros.bag.reader import BagReader, keep_bag
from scara_cpa_ros.bag.recover import recover_bag
from scara_cpa_ros.data.points import merge_repeats
from scara_cpa_ros.data.points_csv import points_csv_text, read_points_csv
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.files import check_output, write_outputs
from scara_cpa_ros.identification.calibration_document import QuarantinedPoint
from scara_cpa_ros.identification.quarantine import identify_robustly


def _clock(ns: int) -> str:
    return time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(ns / 1e9)) + f".{ns % 1_000_000_000:09d} ({ns / 1e9:.9f})"


def bag_info(args: argparse.Namespace) -> None:
    bag = BagReader(args.bag)
    info = bag.info
    start = info["starting_time"]["nanoseconds_since_epoch"]
    duration = info["duration"]["nanoseconds"]
    size = sum(f.stat().st_size for f in args.bag.iterdir() if f.is_file())
    lines = [
        f"Files:             {', '.join(f.name for f in bag.files)}",
        f"Bag size:          {size / 1024:.1f} KiB",
        f"Storage id:        {info['storage_identifier']}",
        f"ROS Distro:        {info.get('ros_distro', '')}",
        f"Duration:          {duration / 1e9:.9f}s",
        f"Start:             {_clock(start)}",
        f"End:               {_clock(start + duration)}",
        f"Messages:          {info['message_count']}",
        "Topic information:",
    ]
    for name, meta in bag.topics.items():
        lines.append(
            f"  Topic: {name} | Type: {meta['type']} | Count: {meta['message_count']} | "
            f"Serialization Format: {meta['serialization_format']}"
        )
    print("\n".join(lines))


def bag_recover(args: argparse.Namespace) -> None:
    recovery = recover_bag(args.bag)
    last = f", the last at {_clock(recovery.last_log_time_ns)}" if recovery.last_log_time_ns else ""
    kept = ", ".join(str(f) for f in recovery.recovered_files) or "none"
    dropped = (
        f"; {recovery.corrupt_chunks} corrupt chunks left out ({recovery.dropped} messages dropped)"
        if recovery.corrupt_chunks
        else "; no corrupt chunk, no message dropped"
    )
    print(f"recovered {recovery.messages} messages{last}{dropped}; the original files kept as: {kept}")


def bag_from_csv(args: argparse.Namespace) -> None:
    points, notes = merge_repeats(read_points_csv(args.points))
    if points.continuous:
        # Its bag would tie each reading to a pose without the speed, and lose the clock offset.
        raise ScaraCpaError(
            f"{args.points}: a continuous campaign's points (joint speed columns): a campaign bag holds a stopped "
            "robot's poses in this version; identify the CSV itself"
        )
    outcome = identify_robustly(points, "vector")
    outcome.required()  # a bag is made of the points identify would take, or none
    # A point of no joint's sweep (label 0) has no place in a plan: set aside, as identify sets it aside.
    unlabelled = [q for q in outcome.quarantined if not 1 <= q.sweep <= points.n_joints]
    for q in map(QuarantinedPoint.of, unlabelled):
        sys.stderr.write(f"scara-cpa: warning: {q.where} (sweep {q.sweep}) set aside: {q.reason}\n")
    points = points.select(~np.isin(points.rows, [q.row for q in unlabelled]))
    for note in notes:
        sys.stderr.write(f"scara-cpa: warning: {note}\n")
    names = tuple(f"joint{k}" for k in range(1, points.n_joints + 1))
    write_campaign_bag(args.bag, points, names, time.time_ns())
    print(f"wrote {len(points)} points of {args.points} into the campaign bag {args.bag}")


def export(args: argparse.Namespace) -> None:
    keep_bag(args.bag)
    check_output(args.points, force=args.force)  # before the bag is read, not after
    campaign = read_campaign(args.bag)
    for reason in campaign.set_aside:
        sys.stderr.write(f"scara-cpa: warning: {reason}\n")
    write_outputs([(args.points, points_csv_text(campaign.points))], force=args.force)
    print(f"exported {len(campaign.points)} tied points of {args.bag} to {args.points}")


def add_commands(commands: argparse._SubParsersAction, parser_class: type) -> None:
    p = commands.add_parser("export", help="write a campaign bag's tied points as a points CSV")
    p.add_argument("bag", type=Path, help="campaign bag directory")
    p.add_argument("points", type=Path, help="points CSV to write (mm, deg)")
    p.add_argument("--force", action="store_true", help="replace an existing file")
    p.set_defaults(run=export)

    bag = commands.add_parser("bag", help="bag tools: info, recover, from-csv")
    tools = bag.add_subparsers(dest="tool", required=True, parser_class=parser_class)
    p = tools.add_parser("info", help="what a bag holds (as ros2 bag info)")
    p.add_argument("bag", type=Path)
    p.set_defaults(run=bag_info)
    p = tools.add_parser("recover", help="make an interrupted recording a complete bag (as ros2 bag reindex)")
    p.add_argument("bag", type=Path)
    p.set_defaults(run=bag_recover)
    p = tools.add_parser("from-csv", help="a campaign bag from a points CSV (e.g. the paper's Appendix A)")
    p.add_argument("points", type=Path)
    p.add_argument("bag", type=Path, help="bag directory to create")
    p.set_defaults(run=bag_from_csv)
