"""The `scara-cpa` command: its parser and the dispatch to each command's module."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from typing import NoReturn

from scara_cpa_ros.cli import interrupts
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.files import forget_reads

PROG = "scara-cpa"


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    # The commands' modules (numpy, scipy, rclpy, SQLAlchemy: seconds on a loaded machine) load here, after
    # main has made SIGINT and SIGTERM a KeyboardInterrupt: a signal meanwhile is the quiet exit 130.
    from scara_cpa_ros.cli import (
        bag_commands,
        check_commands,
        compensation_commands,
        drift_commands,
        graph_commands,
        identify_commands,
        plan_commands,
        registry_commands,
        report_commands,
        simulate_commands,
        urdf_commands,
    )

    parser = _Parser(prog=PROG, description="Identify a SCARA's geometric defects from laser-tracker points (CPA).")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    identify_commands.add_commands(commands)
    simulate_commands.add_commands(commands)
    graph_commands.add_commands(commands)
    bag_commands.add_commands(commands, _Parser)
    urdf_commands.add_commands(commands)
    compensation_commands.add_commands(commands)
    check_commands.add_commands(commands)
    report_commands.add_commands(commands)
    plan_commands.add_commands(commands)
    registry_commands.add_commands(commands, _Parser)
    drift_commands.add_commands(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    forget_reads()
    interrupts.make_interruptible()
    try:
        args = build_parser().parse_args(argv)
    except BaseException as error:
        if not interrupts.interrupted_by(error):
            raise
        sys.stderr.write(f"{PROG}: interrupted while starting: nothing was run, no bag was recorded\n")
        return 130
    try:
        with warnings.catch_warnings():
            # numpy's floating-point warnings are the symptom of a problem each command checks and names.
            warnings.simplefilter("ignore", RuntimeWarning)
            code = args.run(args)
    except ScaraCpaError as error:
        sys.stderr.write(f"{PROG}: error: {error}\n")
        return 2
    except BrokenPipeError:
        return 0
    except BaseException as error:
        if not interrupts.interrupted_by(error):
            raise
        return 130
    return int(code or 0)


def run() -> NoReturn:
    """The `scara-cpa` executable: exits with main's code. An interrupted command exits at once with 130, as
    documented: else CPython (3.11, 3.12) may end it by SIGINT instead, if the KeyboardInterrupt crossed an
    exec() on its way (a dataclass or a namedtuple being made), handled or not. Main has closed everything by
    then."""
    code = main()
    if code == 130:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(130)
    sys.exit(code)


if __name__ == "__main__":
    run()
