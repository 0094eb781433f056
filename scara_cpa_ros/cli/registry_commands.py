"""`scara-cpa registry add|list|get|upgrade` and `history`: the calibrations of every robot, and what a campaign
records."""

from __future__ import annotations

import argparse
import datetime
import json
import re
import sys
from pathlib import Path
from typing import Any

from sqlalchemy.engine import URL

from scara_cpa_ros.errors import RegistryError, ScaraCpaError
from scara_cpa_ros.files import write_outputs
from scara_cpa_ros.registry import (
    Recorded,
    Registry,
    StoredCalibration,
    StoredDriftCheck,
    calibration_entry,
    display,
    registry_url,
)
from scara_cpa_ros.registry.history import History, robot_history
from scara_cpa_ros.report.history import history_page
from scara_cpa_ros.robot import SERIAL, SERIAL_FORM, RobotDescription, read_robot
from scara_cpa_ros.units import PARAMETER_DISPLAY


def add_registry_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--registry", metavar="URL",
                   help="the registry: an SQLite file (PATH or sqlite:///PATH) or postgresql://USER@HOST/DB (default: "
                        "$SCARA_CPA_REGISTRY, else ~/.local/share/scara_cpa_ros/registry.sqlite)")  # fmt: skip


def open_registry(given: str | None, create: bool = False) -> Registry:
    """The registry the command uses, its location said on stderr (stdout may be JSON); made when new only
    for a command that records."""
    url = registry_url(given)
    print(f"registry: {display(url)}", file=sys.stderr)
    return Registry.open(url, create)


def robot_serial(robot: RobotDescription, path: Path) -> str:
    if robot.serial is None:
        raise RegistryError(
            f"{path}: the robot description has no serial: add the robot's serial number (e.g. serial: SC600-12345) "
            "so that the registry knows which robot it is"
        )
    return robot.serial


def simulated_serial(serial: str, seed: int) -> str:
    """The simulator's robot of `seed` (its defects are drawn from the seed: each seed is another robot)."""
    return f"{serial}-seed{seed}"


def recorded_line(recorded: Recorded, serial: str, registry: Registry) -> str:
    what = "recorded" if recorded.new else "was recorded already"
    return f"calibration #{recorded.id} of robot {serial} {what} in the registry {registry.where}"


def campaign_serial(robot: RobotDescription, seed: int) -> str | None:
    """What a simulated campaign's robot is recorded as; None when its description has no serial."""
    return None if robot.serial is None else simulated_serial(robot.serial, seed)


def record_campaign(url: URL, serial: str | None, robot: tuple[RobotDescription, Path], calibration: Path,
                    bag: Path) -> bool:  # fmt: skip
    """Records a campaign's calibration at its end; whether it was. A registry that cannot take it (a full
    disk, an unreachable server) is one line on stderr: the calibration file stays where it was written."""
    description, robot_path = robot
    try:
        if serial is None:
            robot_serial(description, robot_path)
        assert serial is not None
        entry = calibration_entry(calibration, description, robot_path, serial, bag)
        with Registry.open(url) as registry:
            print(recorded_line(registry.record_calibration(entry), serial, registry))
    except ScaraCpaError as error:
        later = f"scara-cpa registry add {calibration} --robot {robot_path} --bag {bag}"
        print(f"scara-cpa: registry: not recorded: {error}; the calibration is {calibration}: record it later with "
              f"{later}{'' if serial is None else f' --serial {serial}'}", file=sys.stderr)  # fmt: skip
        return False
    return True


def iso_date(ns: int) -> str:
    return datetime.datetime.fromtimestamp(ns / 1e9, datetime.UTC).isoformat(timespec="seconds").replace("+00:00", "Z")


DATE_FORMS = (
    "2026-12-17 or 20261217 (the end of that day), 2026-W51 or 2026-W51-4 (the end of that week or day), "
    "2026-12-17T14:30Z, 2026-12-17T14:30:12.5+01:00"
)
"""The forms --at takes (ISO 8601; UTC unless it says otherwise), as registry.md lists them."""


def parse_date(text: str) -> int:
    """An ISO 8601 date or date and time (UTC unless it says otherwise), ns since the epoch, to the second it
    names: the end of a bare day (or week), so that --at 2026-12-17 takes that day's calibrations, and the end
    of the second a time names, so that the very date `registry list` shows takes its calibration."""
    given = text.strip()
    try:
        if "T" in given or " " in given:
            moment = datetime.datetime.fromisoformat(given)
            seconds = given.split("T" if "T" in given else " ", 1)[1]
            whole = not re.search(r"\d\d:\d\d:\d\d\.", seconds)
            end = datetime.timedelta(seconds=1 if re.search(r"\d\d:\d\d:\d\d", seconds) else 60) if whole else None
        else:
            week = re.fullmatch(r"(\d{4})-?W(\d\d)(?:-?([1-7]))?", given)
            if week:
                day = datetime.date.fromisocalendar(int(week[1]), int(week[2]), int(week[3] or 7))
            else:
                day = datetime.date.fromisoformat(given)
            moment, end = datetime.datetime.combine(day, datetime.time()), datetime.timedelta(days=1)
    except ValueError:
        raise RegistryError(f"--at {text!r} is not a date: give an ISO 8601 date, e.g. {DATE_FORMS}") from None
    if moment.tzinfo is None:
        moment = moment.replace(tzinfo=datetime.UTC)
    # Exact to the ns: a float of seconds since the epoch loses the microseconds a stored date keeps.
    ns = (moment - datetime.datetime(1970, 1, 1, tzinfo=datetime.UTC)) // datetime.timedelta(microseconds=1) * 1000
    return ns + (end // datetime.timedelta(microseconds=1) * 1000 - 1 if end is not None else 0)


def calibrations_of(registry: Registry, serial: str) -> list[StoredCalibration]:
    """The robot's calibrations, oldest first; a RegistryError naming the robots known when it has none."""
    found = registry.calibrations(serial)
    if not found:
        known = ", ".join(r.serial for r in registry.robots()) or "none yet"
        raise RegistryError(f"robot {serial}: no calibration in the registry {registry.where} (robots: {known})")
    return found


def _add(args: argparse.Namespace) -> None:
    robot = read_robot(args.robot)
    serial = args.serial or robot_serial(robot, args.robot)
    if not SERIAL.fullmatch(serial):
        raise RegistryError(f"--serial {serial!r}: {SERIAL_FORM}")
    entry = calibration_entry(args.calibration, robot, args.robot, serial, args.bag)
    with open_registry(args.registry, create=True) as registry:
        print(recorded_line(registry.record_calibration(entry), serial, registry))


def _summary(calibration: StoredCalibration) -> dict[str, Any]:
    return {
        "id": calibration.id, "campaign_id": calibration.campaign_id, "date": iso_date(calibration.date_ns),
        "recorded": iso_date(calibration.recorded_ns), "method": calibration.method, "points": calibration.points,
        "sigma_m": calibration.sigma_m, "tracker": calibration.tracker, "bag": calibration.bag_path,
        "bag_sha256": calibration.bag_sha256, "iso9283": calibration.iso9283 is not None,
    }  # fmt: skip


def _list(args: argparse.Namespace) -> None:
    with open_registry(args.registry) as registry:
        listing: list[dict[str, Any]] = []
        for robot in registry.robots():
            unreadable: list[str] = []
            found = registry.calibrations(robot.serial, unreadable)
            registry.drift_checks(robot.serial, unreadable)  # read to be named if damaged; only counted here
            listing.append({"serial": robot.serial, "name": robot.name, "drift_checks": robot.drift_checks,
                            "calibrations": [_summary(c) for c in found], "unreadable": unreadable})  # fmt: skip
        where = registry.where
    if args.json:
        print(json.dumps({"robots": listing}, indent=2))
    else:
        _print_listing(listing)
    damaged = [problem for robot in listing for problem in robot["unreadable"]]
    for problem in damaged:
        print(f"scara-cpa: unreadable: {problem}", file=sys.stderr)
    if damaged:
        raise RegistryError(f"registry {where}: {len(damaged)} records could not be read (named above; the others "
                            "are listed): restore the registry from a backup")  # fmt: skip


def _print_listing(listing: list[dict[str, Any]]) -> None:
    if not listing:
        print("no robot in the registry yet: a campaign records its calibration, or scara-cpa registry add")
    for robot in listing:
        unreadable = f" ({len(robot['unreadable'])} records unreadable)" if robot["unreadable"] else ""
        print(f"{robot['serial']} ({robot['name']}): {len(robot['calibrations'])} calibrations, "
              f"{robot['drift_checks']} drift checks{unreadable}")  # fmt: skip
        for c in robot["calibrations"]:
            sigma = "-" if c["sigma_m"] is None else f"{c['sigma_m'] * 1e3:.4f} mm"
            print(f"  #{c['id']:<4} {c['date']}  campaign {c['campaign_id'] or '(from a CSV)'}  {c['method']}, "
                  f"{c['points']} points, sigma {sigma}{', ISO 9283' if c['iso9283'] else ''}")  # fmt: skip


def _get(args: argparse.Namespace) -> None:
    at_ns = None if args.at is None else parse_date(args.at)
    with open_registry(args.registry) as registry:
        found = calibrations_of(registry, args.serial)
    if args.campaign is not None:
        chosen = [c for c in found if c.campaign_id == args.campaign]
        if not chosen:
            raise RegistryError(f"robot {args.serial}: no calibration of campaign {args.campaign} in the registry")
    elif at_ns is not None:
        chosen = [c for c in found if c.date_ns <= at_ns]
        if not chosen:
            raise RegistryError(f"robot {args.serial}: no calibration at or before {args.at} (the first is of "
                                f"{iso_date(found[0].date_ns)})")  # fmt: skip
    else:
        chosen = found
    calibration = chosen[-1]
    write_outputs([(args.output, calibration.document)], force=args.force)
    print(f"calibration #{calibration.id} of robot {args.serial} ({iso_date(calibration.date_ns)}, campaign "
          f"{calibration.campaign_id or '(from a CSV)'}) written to {args.output}")  # fmt: skip


def _history_text(history: History) -> str:
    """Every calibration with its parameters and their changes, the drift checks at their place in time."""
    lines: list[str] = []
    events = sorted([(e.calibration.date_ns, 0, e) for e in history.entries] +
                    [(c.checked_ns, 1, c) for c in history.drift_checks], key=lambda t: (t[0], t[1]))  # fmt: skip
    for _, _, event in events:
        if isinstance(event, StoredDriftCheck):
            verdict = "CHANGED" if event.changed else "unchanged"
            largest = event.largest_deviation_m * 1e3
            lines.append(f"drift check #{event.id} {iso_date(event.checked_ns)} against calibration "
                         f"#{event.calibration_id}: {verdict} (chi-square {event.statistic:.1f}, threshold "
                         f"{event.threshold:.1f}; largest deviation {largest:.4f} mm)")  # fmt: skip
            continue
        c = event.calibration
        lines.append(f"calibration #{c.id} {iso_date(c.date_ns)}, campaign {c.campaign_id or '(from a CSV)'}: "
                     f"{c.method}, {c.points} points")  # fmt: skip
        lines.append(f"  {'parameter':<10} {'value':>16} {'std':>12} {'change':>12} {'significance':>12} unit")
        for p in event.parameters:
            unit, scale = PARAMETER_DISPLAY[p.unit]
            std = "-" if p.std is None else f"{p.std * scale:.6f}"
            change = "-" if p.change is None else f"{p.change * scale:+.6f}"
            significance = "-" if p.significance is None else f"{p.significance:.1f}"
            lines.append(f"  {p.name:<10} {p.value * scale:>16.6f} {std:>12} {change:>12} {significance:>12} {unit}")
        moved = event.position_change
        if moved is not None:
            u = "" if moved.u_m is None else f" (u {moved.u_m * 1e3:.4f} mm, k = 1)"
            lines.append(f"  the predicted target moved at most {moved.largest_m * 1e3:.4f} mm{u} over the joint "
                         "limits since the previous calibration (base frame)")  # fmt: skip
    return "\n".join(lines)


def _history(args: argparse.Namespace) -> None:
    with open_registry(args.registry) as registry:
        history = robot_history(args.serial, calibrations_of(registry, args.serial), registry.drift_checks(args.serial))
    if args.output is not None:
        write_outputs([(args.output, history_page(history))], force=args.force)
    if args.json:
        print(json.dumps(history.encode(), indent=2))
    else:
        print(_history_text(history))
    if args.output is not None:
        print(f"history page: {args.output}", file=sys.stderr if args.json else sys.stdout)


def _upgrade(args: argparse.Namespace) -> None:
    url = registry_url(args.registry)
    print(f"registry: {display(url)}", file=sys.stderr)
    before, after = Registry.upgrade(url)
    if before == after:
        print(f"the registry {display(url)} is at schema {after} already: nothing to do")
    else:
        print(f"the registry {display(url)} upgraded: schema {before} -> {after}, every record kept")


def serial_argument(text: str) -> str:
    """A robot's serial as typed: refused blank, or with a control character (no serial has one: a newline
    pasted with it would split the error that names it)."""
    if not text.strip() or any(ord(c) < 32 or ord(c) == 127 for c in text):
        raise argparse.ArgumentTypeError(f"the serial {text!r} is blank or has a control character: give it as "
                                         "scara-cpa registry list shows it")  # fmt: skip
    return text


def add_commands(commands: argparse._SubParsersAction, parser_class: type[argparse.ArgumentParser]) -> None:
    p = commands.add_parser("registry", help="the calibrations of every robot: add, list, get, upgrade")
    verbs = p.add_subparsers(dest="verb", required=True, parser_class=parser_class)
    v = verbs.add_parser("add", help="record a calibration made elsewhere")
    v.add_argument("calibration", type=Path, help="calibration YAML (scara-cpa identify --output)")
    v.add_argument("--robot", type=Path, required=True, help="the robot's description YAML (with its serial)")
    v.add_argument("--bag", type=Path, help="the campaign's bag: its plan, campaign id, date, tracker and SHA-256")
    v.add_argument("--serial", type=serial_argument,
                   help="the robot's serial number (default: its description's; a simulated campaign's robot is "
                        "SERIAL-seedN)")  # fmt: skip
    add_registry_option(v)
    v.set_defaults(run=_add)
    v = verbs.add_parser("list", help="every robot and its calibrations")
    v.add_argument("--json", action="store_true", help="print one JSON document")
    add_registry_option(v)
    v.set_defaults(run=_list)
    v = verbs.add_parser("get", help="write a robot's calibration (the latest, a campaign's, or the one at a date)")
    v.add_argument("serial", type=serial_argument, help="the robot's serial number")
    which = v.add_mutually_exclusive_group()
    which.add_argument("--campaign", metavar="ID", help="the calibration of this campaign")
    which.add_argument("--at", metavar="DATE", help="the calibration in force at this ISO 8601 date (UTC)")
    v.add_argument("-o", "--output", type=Path, required=True, help="calibration YAML to write")
    v.add_argument("--force", action="store_true", help="replace an existing output file")
    add_registry_option(v)
    v.set_defaults(run=_get)
    v = verbs.add_parser("upgrade", help="bring a registry made by an older version to this version's schema")
    add_registry_option(v)
    v.set_defaults(run=_upgrade)

    p = commands.add_parser(
        "history", help="a robot's calibrations over time: each parameter's change, the drift checks"
    )
    p.add_argument("serial", type=serial_argument, help="the robot's serial number")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("-o", "--output", type=Path, help="also write the history as an HTML page")
    p.add_argument("--force", action="store_true", help="replace an existing output file")
    add_registry_option(p)
    p.set_defaults(run=_history)
