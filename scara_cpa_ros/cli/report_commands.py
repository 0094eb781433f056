"""`scara-cpa report`: a campaign bag's report, one self-contained HTML page a person opens from disk."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from scara_cpa_ros.bag.reader import side_files
from scara_cpa_ros.files import check_output, write_outputs
from scara_cpa_ros.report import campaign_report


def default_report_path(bag: Path) -> Path:
    """Beside the bag: <bag>.report.html."""
    return bag.parent / f"{bag.name}.report.html"


def write_report(bag: Path, output: Path, robot: Path | None = None, force: bool = False) -> str:
    """Writes the report of `bag` to `output`; returns the line that says so (size and time taken)."""
    started = time.monotonic()
    campaign_files = (*side_files(bag), *sorted(bag.glob("*")))
    check_output(output, campaign_files, force)  # refused before the seconds of rendering, not after
    text = campaign_report(bag, robot)
    write_outputs([(output, text)], campaign_files, force=force)  # read or not, they are the campaign's
    return f"report: {output} ({len(text.encode()) / 1024:.0f} KiB, made in {time.monotonic() - started:.1f} s)"


def report(args: argparse.Namespace) -> None:
    print(write_report(args.bag, args.output or default_report_path(args.bag), args.robot, args.force))


def add_commands(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("report", help="a campaign bag's report: one HTML page with its tables and figures")
    p.add_argument("bag", type=Path, help="campaign bag directory")
    p.add_argument("-o", "--output", type=Path, help="HTML file to write (default: <bag>.report.html beside it)")
    p.add_argument("--robot", type=Path,
                   help="robot description (default: the shipped one for the calibration's joints)")  # fmt: skip
    p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.set_defaults(run=report)
