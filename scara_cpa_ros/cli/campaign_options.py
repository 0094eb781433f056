"""The options of `scara-cpa campaign` and `launch`, every one checked before anything starts, the campaign's
estimated time, and the files it writes."""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass
from pathlib import Path

from scara_cpa_ros.config import config_file
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.files import output_directory, plain_name
from scara_cpa_ros.graph import check_domain_id, default_domain_id
from scara_cpa_ros.identification.quarantine import joint_error_order
from scara_cpa_ros.identification.time_offset import MAX_TIME_OFFSET_S
from scara_cpa_ros.planning.observability import check_identifiable
from scara_cpa_ros.robot import RobotDescription
from scara_cpa_ros.sequencing import Plan, StopTiming, campaign_duration_s, read_plan_for_robot
from scara_cpa_ros.verification import PASSES, PoseTest, iso_positions

TIME_SCALE = 12.0
TRACKERS = ("sim", "emscon")
"""The simulated trackers a graph may run (--tracker)."""
"""The simulation's default speed, simulated seconds per wall second: the robot moves, settles and dwells,
and the tracker streams and measures, twelve times faster than they would in a cell (a real robot runs at
1); at 10 the main job took 83-94 s, its 358 stops each paying the tracker's fast point."""
STARTUP_S = 10.0
"""Wall time a campaign takes beside its stops: the graph coming up, the identification, the bag closed."""
FITTING_S_PER_READING = 5e-4
"""Wall time the identification of a continuous campaign takes a reading with joint errors (`auto`'s
cross-validation: 37 s for the two-speed plan's 70 500 readings on a 2-core machine), counted in the estimate."""
POSE_TEST_STOP = StopTiming(settle_s=0.2)
"""The pose test's moves are long: the simulator's settling, in proportion to the move, takes about 0.2 s
to fall within the standstill thresholds."""


@dataclass(frozen=True)
class CampaignFiles:
    """What a campaign writes, beside its bag: `<name>.calibration.yaml`, `.verification.json`,
    `.report.html` and the nodes' logs `<name>.logs/`."""

    bag: Path
    calibration: Path
    verification: Path
    report: Path
    logs: Path

    @classmethod
    def named(cls, directory: Path, name: str) -> CampaignFiles:
        """The files of a campaign named `name` (a plain name) in `directory` (made if missing); a
        ScaraCpaError when one of them exists (a campaign never replaces one)."""
        plain_name(name, "--name")
        output_directory(directory, "--bag-directory")
        files = cls(
            directory / name,
            directory / f"{name}.calibration.yaml",
            directory / f"{name}.verification.json",
            directory / f"{name}.report.html",
            directory / f"{name}.logs",
        )
        for path in (files.bag, files.calibration, files.verification, files.report, files.logs):
            if path.exists():
                raise ScaraCpaError(f"{path} exists: choose another --name; a campaign never replaces one")
        return files


@dataclass(frozen=True)
class CampaignOptions:
    plan_path: Path
    plan: Plan
    robot: RobotDescription
    robot_path: Path
    pose_test: PoseTest | None
    """None with --no-verify."""
    method: str
    joint_errors: str
    """What the identification node fits beyond geometry: none, auto or K (quarantine.joint_error_order)."""
    seed: int
    time_scale: float
    beam_breaks: float
    tracker_clock_offset_s: float
    tracker: str
    """sim (tracker_sim) or emscon (emscon_sim and the leica_tracker driver)."""
    sim_joint_errors: bool
    """The simulated arm's joint errors beyond geometry (drawn from the seed), or none."""
    domain: int
    estimate_s: float
    timeout_s: float
    files: CampaignFiles

    @classmethod
    def of(cls, args: argparse.Namespace) -> CampaignOptions:
        """The options given, each refused in one line before anything is started."""
        if not 2 <= args.verify_cycles <= 1000:
            raise ScaraCpaError(f"--verify-cycles {args.verify_cycles}: give 2 to 1000 cycles (ISO 9283 asks for 30)")
        check_graph_options(args)
        plan_path = args.plan or config_file("paper_plan.yaml")
        plan, _, robot, robot_path = read_plan_for_robot(Path(plan_path), args.robot)
        check_identifiable(plan, robot, Path(plan_path))
        pose_test = None if args.no_verify else PoseTest(iso_positions(robot), args.verify_cycles)
        joint_error_order(args.joint_errors, "--joint-errors")
        return cls.measuring(args, Path(plan_path), plan, (robot, robot_path), pose_test, args.method, "campaign",
                             args.joint_errors)  # fmt: skip

    @classmethod
    def measuring(
        cls, args: argparse.Namespace, plan_path: Path, plan: Plan, robot: tuple[RobotDescription, Path],
        pose_test: PoseTest | None, method: str, kind: str, joint_errors: str = "none",
    ) -> CampaignOptions:  # fmt: skip
        """The options of a graph measuring `plan` (a campaign's, or a drift check's: `kind` names its files
        when --name does not), the graph options of `args` checked already (check_graph_options)."""
        estimate = estimate_s(plan, robot[0], args.time_scale, pose_test)
        if plan.continuous and joint_errors != "none":
            estimate += FITTING_S_PER_READING * plan.readings()
        if args.tracker == "emscon" and plan.continuous and args.time_scale > 1:
            raise ScaraCpaError(
                f"--tracker emscon with a continuous plan at --time-scale {args.time_scale:g}: the TPI streams at most "
                "1 kHz of wall time (lTimeSeparation in whole ms), so 1 kHz of simulated time needs --time-scale 1"
            )
        return cls(
            plan_path, plan, *robot, pose_test, method, joint_errors, args.seed, args.time_scale,
            args.beam_breaks, args.tracker_clock_offset_ms / 1e3, args.tracker, args.sim_joint_errors,
            args.domain_id if args.domain_id is not None else default_domain_id(), estimate,
            _timeout_s(args.timeout, estimate),
            CampaignFiles.named(args.bag_directory, _default_name(kind) if args.name is None else args.name),
        )  # fmt: skip


def _default_name(kind: str) -> str:
    """A campaign's (or drift check's) name when none is given ('' is a name given, and refused)."""
    return time.strftime(f"{kind}_%Y%m%d_%H%M%S")


def check_graph_options(args: argparse.Namespace) -> None:
    """The options of the simulated graph (cli.graph_commands.graph_options), each refused in one line."""
    if args.domain_id is not None:
        check_domain_id(args.domain_id)
    else:
        default_domain_id()  # the environment's ROS_DOMAIN_ID, checked before any node starts
    if not (math.isfinite(args.time_scale) and 0 < args.time_scale <= 100):
        raise ScaraCpaError(f"--time-scale {args.time_scale:g}: give simulated seconds per wall second, in (0, 100]")
    if not 0 <= args.beam_breaks < 1:
        raise ScaraCpaError(f"--beam-breaks {args.beam_breaks:g}: give a probability in [0, 1)")
    if not (
        math.isfinite(args.tracker_clock_offset_ms) and abs(args.tracker_clock_offset_ms) <= MAX_TIME_OFFSET_S * 1e3
    ):
        raise ScaraCpaError(f"--tracker-clock-offset-ms {args.tracker_clock_offset_ms:g}: give at most "
                            f"{MAX_TIME_OFFSET_S * 1e3:g} ms either way")  # fmt: skip
    if args.seed < 0:
        raise ScaraCpaError(f"--seed {args.seed}: give a seed of 0 or more")
    if args.timeout is not None and not (math.isfinite(args.timeout) and args.timeout > 0):
        raise ScaraCpaError(f"--timeout {args.timeout:g}: give a positive number of seconds")


def estimate_s(plan: Plan, robot: RobotDescription, time_scale: float, pose_test: PoseTest | None) -> float:
    """The campaign's estimated wall time, s: its stops at the sequencer's default dwell, the pose test's
    two passes from where the plan ends, and the start-up."""
    campaign = campaign_duration_s(plan, robot, StopTiming(), time_scale)
    if pose_test is None:
        return campaign + STARTUP_S
    stops = pose_test.plan(pose_test.positions.q, robot.joint_types)
    last = plan.q[-1] if len(plan) else None
    verification = len(PASSES) * campaign_duration_s(stops, robot, POSE_TEST_STOP, time_scale, start=last)
    return campaign + verification + STARTUP_S


def _timeout_s(timeout: float | None, estimate_s: float) -> float:
    """--timeout, refused when shorter than the plan's estimate; by default twice the estimate and a minute."""
    if timeout is None:
        return 2 * estimate_s + 60.0
    if timeout < estimate_s:
        raise ScaraCpaError(
            f"--timeout {timeout:g} s is shorter than the plan's estimated {estimate_s:.0f} s: give a longer "
            "--timeout, a larger --time-scale, or a shorter plan (see scara-cpa campaign --check)"
        )
    return float(timeout)
