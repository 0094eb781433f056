"""The robot's side of a campaign (joint states, trajectories, standing still), clause by clause, on what a
probe observed."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from scara_cpa_ros.checks.verdict import Clause
from scara_cpa_ros.robot.description import RobotDescription, in_joint_order
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.units import describe_joint_value

SETTLE_TIMEOUT_S = 5.0
"""How long after a planned move the robot has, by default, to stand still (the sequencer's settle_timeout_s)."""
MIN_RATE_HZ = 20.0
"""Joint states a second, at least: the stopped-robot rule needs several within its 0.1 s dwell."""


@dataclass
class JointSample:
    received_ns: int
    names: list[str]
    q: np.ndarray
    v: np.ndarray


@dataclass
class Move:
    """One commanded move of one joint (and the way back is another)."""

    joint: int
    start: np.ndarray
    goal: np.ndarray
    sent_ns: int
    planned_s: float
    stopped_ns: int | None = None
    """When the stopped-robot rule first held, None if it did not within the timeout."""
    reached: np.ndarray | None = None
    """The joints' positions then."""
    others_moved: float = 0.0
    """Largest distance of another joint from its start during the move, rad or m."""


@dataclass
class RobotObservation:
    samples: list[JointSample] = field(default_factory=list)
    moves: list[Move] = field(default_factory=list)
    tolerance: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """Per joint, the position tolerance of the stopped-robot rule."""
    dwell_ns: int = 0
    """How long the rule wants the robot still."""
    settle_timeout_s: float = SETTLE_TIMEOUT_S
    """How long after a planned move it may take."""


def _states(obs: RobotObservation, _robot: RobotDescription) -> Clause:
    return Clause(1, "joint states", bool(obs.samples), f"{len(obs.samples)} states on /joint_states")


def _names(obs: RobotObservation, robot: RobotDescription) -> Clause:
    names = obs.samples[0].names if obs.samples else []
    missing = [n for n in robot.joint_names if n not in names]
    repeated = sorted({n for n in names if names.count(n) > 1})
    others = [n for n in names if n not in robot.joint_names]
    seen = f"missing {missing or 'none'}, repeated {repeated or 'none'}, other joints (ignored) {others or 'none'}"
    return Clause(2, "joint names", bool(names) and not missing and not repeated, seen)


def _rate(obs: RobotObservation, _robot: RobotDescription) -> Clause:
    if len(obs.samples) < 2:
        return Clause(3, "rate", False, "fewer than two joint states")
    span = (obs.samples[-1].received_ns - obs.samples[0].received_ns) / NS_PER_S
    rate = (len(obs.samples) - 1) / span if span > 0 else 0.0
    return Clause(3, "rate", rate >= MIN_RATE_HZ, f"{rate:.0f} Hz (at least {MIN_RATE_HZ:g} Hz)")


def _positions(obs: RobotObservation, robot: RobotDescription) -> Clause:
    ordered = [q[0] for q in (in_joint_order(robot.joint_names, s.names, s.q, s.v) for s in obs.samples) if q]
    if not ordered or not np.all(np.isfinite(ordered)):
        return Clause(4, "positions", False, "no state with every joint's finite position")
    beyond = [bool(b) for b in np.atleast_1d(robot.outside_limits(np.array(ordered)).any(axis=0))]
    names = [j.name for j, out in zip(robot.joints, beyond, strict=True) if out]
    return Clause(4, "positions", not names, f"beyond the limits: {names or 'none'}")


def _velocities(obs: RobotObservation, _robot: RobotDescription) -> Clause:
    lengths = {len(s.v) for s in obs.samples}
    given = lengths == {len(obs.samples[0].names)} if obs.samples else False
    finite = all(np.all(np.isfinite(s.v)) for s in obs.samples)
    seen = "given for every joint" if given else "empty: the speed between two states stands in for it"
    return Clause(5, "velocities", bool(obs.samples) and (given or lengths == {0}) and finite, seen)


def _follows(obs: RobotObservation, robot: RobotDescription) -> Clause:
    if not obs.moves:
        return Clause(6, "trajectory", False, "no move was made (the states above failed)")
    missed = []
    for move in obs.moves:
        joint = robot.joints[move.joint]
        if move.reached is None or abs(move.reached[move.joint] - move.goal[move.joint]) > obs.tolerance[move.joint]:
            missed.append(f"{joint.name} to {describe_joint_value(move.goal[move.joint], joint.type)}")
    seen = f"{len(obs.moves) - len(missed)} of {len(obs.moves)} moves reached their goal" + (
        f"; missed: {', '.join(missed)}" if missed else ""
    )
    return Clause(6, "trajectory", not missed, seen)


def _stands_still(obs: RobotObservation, robot: RobotDescription) -> Clause:
    never = sorted({robot.joints[m.joint].name for m in obs.moves if m.stopped_ns is None})
    if obs.moves and not never:
        return Clause(7, "standstill", True, "the stopped-robot rule held after every move")
    moves = f"the moves of {never}" if never else "any move"
    seen = f"the stopped-robot rule did not hold within {obs.settle_timeout_s:g} s after {moves}"
    return Clause(7, "standstill", False, seen)


def _others_still(obs: RobotObservation, robot: RobotDescription) -> Clause:
    moved = sorted({robot.joints[m.joint].name for m in obs.moves if m.others_moved > obs.tolerance.max()})
    seen = f"other joints moved during the moves of {moved}" if moved else "other joints held during each move"
    return Clause(8, "one joint at a time", bool(obs.moves) and not moved, seen)


def robot_clauses(obs: RobotObservation, robot: RobotDescription) -> list[Clause]:
    """Each clause, passed or failed, with what was seen."""
    checks = (_states, _names, _rate, _positions, _velocities, _follows, _stands_still, _others_still)
    return [check(obs, robot) for check in checks]


def settle_times(obs: RobotObservation, robot: RobotDescription) -> dict[str, list[float]]:
    """Per joint, for each of its moves: how long after the planned move's end the robot was still for
    good (the stopped-robot rule's dwell not counted), s."""
    times: dict[str, list[float]] = {}
    for move in obs.moves:
        if move.stopped_ns is not None:
            settle = (move.stopped_ns - obs.dwell_ns - move.sent_ns) / NS_PER_S - move.planned_s
            times.setdefault(robot.joints[move.joint].name, []).append(settle)
    return times
