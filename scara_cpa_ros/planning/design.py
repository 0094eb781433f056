"""Campaign design: one sweep per joint, each sweep's home pose, range and stops chosen to minimise the worst
predicted position uncertainty over the joint ranges (planning.observability)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import yaml
from scipy.optimize import differential_evolution

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.sweeps import SweepLimits
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE
from scara_cpa_ros.planning.observability import PlanEvaluator, check_poses
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.sequencing.continuous import approach_away, ramp_length
from scara_cpa_ros.sequencing.plan import ContinuousSweep, Plan, sweep_plan
from scara_cpa_ros.sequencing.plan_file import FORMAT as PLAN_FORMAT
from scara_cpa_ros.sequencing.plan_file import FORMAT_VERSION as PLAN_FORMAT_VERSION
from scara_cpa_ros.units import describe_joint_value, display_scales, joint_unit

REPEATS_PER_SWEEP = 4
"""Poses measured twice, the target re-seated between: as the paper's plan, 4 per sweep."""
SWEEPS_PER_RANGE = 12
"""How many times a designed continuous plan sweeps each range: the readings of one sweep share the rest
errors of the joints it holds still, so its thousands of readings predict the robot no better than a few
stops; sweeps of the range, each approached afresh, average them. On the graph, over seeds 1-10, six left one
seed's mean prediction error at 500 poses at 0.73 and 0.62 of the 56 stops' (docs/continuous.md), twelve at
most half of it for every seed."""
REVERSAL_LEG_RAD = np.deg2rad(2.0)
"""A designed reversal test's leg to its pose before each reversal: longer than the sequencer's long leg
(robot.approach.LONG_LEG_RAD), so that each stop's travel since the reversal is known."""
REVERSAL_TRAVELS_RAD = np.deg2rad([0.02, 0.04, 0.08, 0.14, 0.24, 0.4, 0.7])
"""A designed reversal test's stops back from its pose after each reversal: through a harmonic drive's take-up
travel (1-3 mrad) and past it, as paper_joint_errors_plan.yaml's."""
_SEARCH_POSES = 500
"""Check poses while searching; the plan's figures are then taken over planning.observability's full set."""


@dataclass(frozen=True)
class DesignedSweep:
    joint: int
    """1-based: the joint that moves."""
    home: np.ndarray
    """(n,) SI: the sweep's first pose (the other joints' values, and this joint's first stop)."""
    values: np.ndarray
    """SI: the stops of the moving joint, in order."""
    repeat: np.ndarray
    """The values measured a second time."""


@dataclass(frozen=True)
class Spacing:
    """The least distance between two stops of a sweep: rad for a revolute joint, m for a prismatic one."""

    revolute_rad: float = np.deg2rad(1.0)
    prismatic_m: float = 1e-3


def designed_plan(joint_types: tuple[str, ...], sweeps: list[DesignedSweep]) -> Plan:
    """The plan of the designed sweeps, in order: each stop, and each repeated stop twice in a row (none of no
    sweeps)."""
    plans = [sweep_plan(joint_types, s.home, {s.joint: s.values}, {s.joint: s.repeat}) for s in sweeps]
    sweep = np.concatenate([np.zeros(0, dtype=int), *(p.sweep for p in plans)])
    return Plan(tuple(joint_types), sweep, np.concatenate([np.zeros((0, len(joint_types))), *(p.q for p in plans)]))


class _Layout:
    """Maps the search's unit-cube variables to sweeps: per sweep, the other joints' home values, then where
    the range starts and how wide it is (between the least the stops' spacing and CPA allow, and the joint's
    travel: at most one turn less a step for a revolute joint, so no two stops coincide)."""

    def __init__(self, robot: RobotDescription, stops: int, spacing: Spacing, repeats: int) -> None:
        n = len(robot.joints)
        distinct = stops - repeats * n
        self.counts = [distinct // n + (1 if k < distinct % n else 0) for k in range(n)]
        self.repeats = repeats
        self.lower, self.upper = robot.lower, robot.upper
        self.types = robot.joint_types
        limits = SweepLimits()
        self.width_min, self.width_max = [], []
        for k, kind in enumerate(self.types):
            step = spacing.revolute_rad if kind == REVOLUTE else spacing.prismatic_m
            least = max((self.counts[k] - 1) * step, limits.min_span_rad if kind == REVOLUTE else limits.min_span_m)
            travel = self.upper[k] - self.lower[k]
            if kind == REVOLUTE:
                travel = min(travel, 2 * np.pi * (self.counts[k] - 1) / self.counts[k])
            if least > travel:
                raise ScaraCpaError(
                    f"joint {k + 1} cannot hold {self.counts[k]} stops at the least spacing within its travel: "
                    "ask for fewer stops, or a smaller spacing"
                )
            self.width_min.append(least)
            self.width_max.append(travel)
        self.size = n * (n + 1)

    def sweeps(self, x: np.ndarray) -> list[DesignedSweep]:
        n = len(self.types)
        span = self.upper - self.lower
        home_range = np.where(np.array(self.types) == PRISMATIC, span, np.minimum(span, 2 * np.pi))
        sweeps = []
        for k in range(n):
            chunk = x[k * (n + 1) : (k + 1) * (n + 1)]
            home = self.lower + chunk[:n] * home_range
            width = self.width_min[k] + chunk[n] * (self.width_max[k] - self.width_min[k])
            start = self.lower[k] + chunk[k] * (span[k] - width)  # the moving joint's home slot places its range
            values = np.linspace(start, start + width, self.counts[k])
            home[k] = values[0]  # where the sweep starts: the file's home is a pose the robot takes
            picks = np.round(np.linspace(0, self.counts[k] - 1, self.repeats + 2)[1:-1]).astype(int)
            sweeps.append(DesignedSweep(k + 1, home, values, values[np.unique(picks)]))
        return sweeps


def design(
    robot: RobotDescription,
    evaluator: PlanEvaluator,
    stops: int,
    spacing: Spacing | None = None,
    repeats: int = REPEATS_PER_SWEEP,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> list[DesignedSweep]:
    """The sweeps that minimise the worst predicted position uncertainty over the joint ranges, found by
    differential evolution (seeded: the same plan each run); `progress(done, total)` after each plan
    evaluated (total: the most the search makes)."""
    spacing = spacing or Spacing()
    n = len(robot.joints)
    limits = SweepLimits()
    least = sum(
        (limits.min_poses_revolute if t == REVOLUTE else limits.min_poses_prismatic) + repeats
        for t in robot.joint_types
    )
    if stops < least:
        raise ScaraCpaError(f"--stops {stops}: a sweep per joint with {repeats} repeats needs at least {least}")
    layout = _Layout(robot, stops, spacing, repeats)
    search = PlanEvaluator(robot, evaluator.noise_m, check_poses(robot, _SEARCH_POSES, seed=1))

    popsize, maxiter = max(4, 40 // layout.size), 40 if n <= 2 else 25
    evaluations = [0, popsize * layout.size * (maxiter + 1)]

    def worst(x: np.ndarray) -> float:
        u = search.worst_u(designed_plan(robot.joint_types, layout.sweeps(x)))
        evaluations[0] += 1
        if progress is not None:
            progress(*evaluations)
        return u

    start = np.full(layout.size, 0.5)
    for k in range(n):
        start[k * (n + 1) + n] = 1.0  # every range as wide as it may be: the paper's practice
    found = differential_evolution(
        worst,
        [(0.0, 1.0)] * layout.size,
        x0=start,
        seed=seed,
        popsize=popsize,
        maxiter=maxiter,
        tol=1e-3,
        polish=False,
    )
    return layout.sweeps(found.x)


def continuous_sweeps(
    robot: RobotDescription,
    sweeps: list[DesignedSweep],
    speeds: np.ndarray,
    times: int = SWEEPS_PER_RANGE,
    two_speeds: bool = False,
) -> tuple[ContinuousSweep, ...]:
    """Each designed sweep measured continuously, both ways, at speeds[k] (SI) for joint k, `times` times in a
    row (with `two_speeds`, the last half of them at half that speed: a joint's lost motion is then told from
    the clock offset, which grows with the speed): the range of its stops, narrowed where the ramps to and
    from that speed would pass the joint's limits."""
    continuous = []
    for sweep in sweeps:
        k = sweep.joint - 1
        joint = robot.joints[k]
        ramp = ramp_length(ContinuousSweep(sweep.joint, sweep.home, 0.0, 0.0, float(speeds[k])), joint)
        low, high = max(sweep.values[0], joint.lower + ramp), min(sweep.values[-1], joint.upper - ramp)
        if high <= low:
            raise ScaraCpaError(
                f"joint {sweep.joint} at {describe_joint_value(float(speeds[k]), joint.type)}/s needs "
                f"{describe_joint_value(ramp, joint.type)} to reach its speed and as much to stop, more than its "
                "range leaves: lower the speed"
            )
        # Each held joint approached from below (sequencing.continuous.approach_pose): room for it kept, and a
        # micro-unit more, so that the file's rounding keeps it.
        least = robot.lower + [approach_away(j.type) + 1e-6 for j in robot.joints]
        home = np.where(np.arange(len(robot.joints)) == k, sweep.home, np.maximum(sweep.home, least))
        slow = times // 2 if two_speeds else 0
        at = [float(speeds[k])] * (times - slow) + [float(speeds[k]) / 2] * slow
        continuous += [ContinuousSweep(sweep.joint, home, float(low), float(high), speed) for speed in at]
    return tuple(continuous)


def reversal_test_sweeps(robot: RobotDescription, sweeps: list[DesignedSweep]) -> list[DesignedSweep]:
    """A reversal test (ISO 230-2's reversal value, in steps) of each revolute joint, at two poses a third and two
    thirds along its designed range, the other joints at the sweep's home: each pose approached over
    REVERSAL_LEG_RAD from below, then the stops REVERSAL_TRAVELS_RAD back from it; the same from above. From its
    stops `identify` tells the lost motion's take-up travel (identification.reversal_test)."""
    reach = REVERSAL_LEG_RAD + REVERSAL_TRAVELS_RAD[-1]
    tests = []
    for sweep in sweeps:
        joint = robot.joints[sweep.joint - 1]
        if joint.type != REVOLUTE:
            continue
        low, high = max(sweep.values.min(), joint.lower + reach), min(sweep.values.max(), joint.upper - reach)
        if high <= low:
            raise ScaraCpaError(
                f"joint {sweep.joint}'s range leaves no room for a reversal test "
                f"({describe_joint_value(reach, REVOLUTE)} each way of its poses): design without --reversal-test"
            )
        values: list[float] = []
        for pose in (low + (high - low) / 3, low + 2 * (high - low) / 3):
            for side in (-1.0, 1.0):
                values += [pose + side * REVERSAL_LEG_RAD, pose, *(pose + side * REVERSAL_TRAVELS_RAD)]
        home = sweep.home.copy()
        home[sweep.joint - 1] = values[0]
        tests.append(DesignedSweep(sweep.joint, home, np.array(values), np.zeros(0)))
    return tests


def plan_text(robot: RobotDescription, sweeps: Sequence[DesignedSweep | ContinuousSweep], header: str) -> str:
    """The plan file (msg_docs/topics.md: degrees and mm) of the designed sweeps, stopped or continuous, after
    `header` (comment lines)."""
    scales = display_scales(robot.joint_types)

    def rounded(values: np.ndarray | float, scale: np.ndarray | float) -> Any:
        scaled = np.round(np.asarray(values, dtype=float) * scale, 6)
        return scaled.tolist() if scaled.ndim else float(scaled)

    entries: list[dict[str, Any]] = []
    for sweep in sweeps:
        scale = scales[sweep.joint - 1]
        if isinstance(sweep, ContinuousSweep):
            # The range rounded inwards: its ramps stay within the limits the design kept them in.
            low, high = math.ceil(sweep.low * scale * 1e6) / 1e6, math.floor(sweep.high * scale * 1e6) / 1e6
            entries.append({"joint": sweep.joint, "mode": "continuous", "home": rounded(sweep.home, scales),
                            "from": low, "to": high, "speed": rounded(sweep.speed, scale)})  # fmt: skip
        else:
            values, repeat = rounded(sweep.values, scale), rounded(sweep.repeat, scale)
            entries.append({"joint": sweep.joint, "home": rounded(sweep.home, scales), "values": values,
                            "repeat": repeat})  # fmt: skip
    document = {
        "format": PLAN_FORMAT,
        "format_version": PLAN_FORMAT_VERSION,
        "units": {"angle": joint_unit(REVOLUTE), "length": joint_unit(PRISMATIC)},
        "joints": [{"name": j.name, "type": j.type} for j in robot.joints],
        "sweeps": entries,
    }
    body = yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=120)
    return "".join(f"# {line}\n" for line in header.splitlines()) + body
