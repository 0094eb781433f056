"""A continuous sweep's readings tied to the joints at their stamps: the joint's lines out and back from the
joint states, the readings at constant speed told by the target's own travel, and the first clock offset."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.identification.geometry import circle_fit, line_fit, plane_fit
from scara_cpa_ros.sequencing.plan import ContinuousSweep
from scara_cpa_ros.stamps import NS_PER_S

EDGE_FRACTION = 0.01
"""Readings this close (a fraction of the sweep's range) to either end of the constant-speed stretch are
left out: the travel that tells them is measured, with the tracker's noise and the robot's defects."""
SPEED_TOLERANCE = 0.05
"""The speed the readings show, against the joint states', at most this far apart (a fraction)."""
REST_S = 0.04
"""The readings of the first and the last REST_S of a sweep's stream show the robot at rest."""
MIN_JOINT_STATES = 10
"""Joint states at constant speed, each way, below which a sweep is not paired."""
MIN_READINGS = 20
"""Readings at constant speed, each way, below which a sweep is not paired."""
MAX_REST_SPREAD_M = 1e-4
"""The rest readings' spread (median distance from their median) at most: a tracker's noise is some um."""
CONSTANT_SPEED_TOLERANCE = 5e-3
"""The joint's departure from a straight line in time, at most, as a fraction of the sweep's range."""


@dataclass(frozen=True)
class PairedSweep:
    """One continuous sweep's readings at constant speed, each tied to the joints at its stamp."""

    number: int
    """1-based, in the plan's order of continuous sweeps."""
    joint: int
    stamps_ns: np.ndarray
    """(m,) the readings' stamps (tracker clock)."""
    q: np.ndarray
    """(m, n) the joint values at each stamp read on the robot's clock (SI)."""
    dq: np.ndarray
    """(m, n) the joint speeds there (SI per second of the stamps' clock)."""
    p_tracker: np.ndarray
    """(m, 3) m."""
    first_offset_s: float
    """The clock offset the sweep's turns give (tracker minus robot, s): a first estimate, the identification
    fits it."""


def missing_readings(stamps: np.ndarray) -> tuple[int, float]:
    """How many readings are missing from a run's stream (relative ns, sorted), by the gaps in their stamps
    (the readings come 1/rate apart, none skipped), and the longest gap (s)."""
    steps = np.diff(stamps)
    if len(steps) < 2 or (period := float(np.median(steps))) <= 0.0:
        return 0, 0.0
    gaps = steps[steps > 1.5 * period]
    return int(np.sum(np.round(gaps / period) - 1.0)), float(gaps.max(initial=0.0)) / NS_PER_S


def _line(t: np.ndarray, q: np.ndarray) -> tuple[float, float, float]:
    """q = a + b t by least squares: a, b and the largest departure from it."""
    b, a = np.polyfit(t, q, 1)
    return float(a), float(b), float(np.max(np.abs(q - (a + b * t))))


def _spread(rest: np.ndarray) -> float:
    return float(np.median(np.linalg.norm(rest - np.median(rest, axis=0), axis=1)))


def _travel(p: np.ndarray, revolute: bool) -> np.ndarray:
    """(m,) how far the joint has gone from the first reading, as the readings show it: the angle swept
    about the circle they lie on (rad), or the distance along their line (m); positive out."""
    if revolute:
        circle = circle_fit(p, plane_fit(p))
        position = np.unwrap(circle.azimuths)
    else:
        position = line_fit(p).positions
    travel = position - position[0]
    return np.asarray(travel * np.sign(travel[int(np.argmax(np.abs(travel)))]))


def _crossing(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    """The time at which two lines (intercept, slope, departure) meet: the sweep's turn."""
    return (b[0] - a[0]) / (a[1] - b[1])


def pair(number: int, sweep: ContinuousSweep, states: np.ndarray, readings: np.ndarray, origin_ns: int,
         revolute: bool) -> PairedSweep | str:  # fmt: skip
    """The sweep's readings at constant speed tied to the joints, or why they cannot be.

    The robot's lines come from the joint states between `low` and `high`; the readings at constant speed are
    told by how far the target has gone from its rest (its own geometry, not the clocks), so that a gap in
    either stream costs only what is missing. Both turns, where the out and back lines cross, give the first
    estimate of the clock offset."""
    k = sweep.joint - 1
    if len(states) < 2 * MIN_JOINT_STATES:
        return f"{len(states)} joint states during the sweep: the robot did not sweep"
    t, q = states[:, 0] / NS_PER_S, states[:, 1:]
    inside = (q[:, k] >= sweep.low) & (q[:, k] <= sweep.high)
    turn = int(np.argmax(q[:, k]))
    legs = [inside & (np.arange(len(t)) < turn), inside & (np.arange(len(t)) > turn)]
    if min(int(leg.sum()) for leg in legs) < MIN_JOINT_STATES:
        return f"fewer than {MIN_JOINT_STATES} joint states at constant speed each way: the robot did not sweep"
    span = sweep.high - sweep.low
    out, back = (_line(t[leg], q[leg, k]) for leg in legs)
    if out[1] <= 0 or back[1] >= 0 or max(out[2], back[2]) > CONSTANT_SPEED_TOLERANCE * span:
        return "the joint did not move at a constant speed out and back between the sweep's ends"
    stamps_s, p = readings[:, 0] / NS_PER_S, readings[:, 1:4]
    if len(p) < 2 * MIN_READINGS:
        return f"{len(p)} readings streamed: too few to tie"
    at_rest = [stamps_s <= stamps_s[0] + REST_S, stamps_s >= stamps_s[-1] - REST_S]
    if min(int(r.sum()) for r in at_rest) < 5 or max(_spread(p[r]) for r in at_rest) > MAX_REST_SPREAD_M:
        return f"the target was not at rest in the stream's first and last {REST_S:g} s: no sweep seen"
    travel = _travel(p, revolute)
    ramp = sweep.low - q[0, k]
    margin = EDGE_FRACTION * span
    steady = (travel >= ramp + margin) & (travel <= ramp + span - margin)
    far = int(np.argmax(travel))
    windows = [steady & (np.arange(len(p)) < far), steady & (np.arange(len(p)) > far)]
    if min(int(w.sum()) for w in windows) < MIN_READINGS:
        return f"fewer than {MIN_READINGS} readings at constant speed each way"
    seen = [_line(stamps_s[w], travel[w]) for w in windows]
    if not all(abs(abs(line[1]) / out[1] - 1) < SPEED_TOLERANCE for line in seen):
        return "the readings do not move as fast as the joint's states say it did: not this sweep's readings"
    offset_s = _crossing(*seen) - _crossing(out, back)
    home = np.median(q[legs[0] | legs[1]], axis=0)
    tied_q, tied_dq = [], []
    for window, (a, b, _) in zip(windows, (out, back), strict=True):
        values = np.tile(home, (int(window.sum()), 1))
        # The joint at the reading's own stamp read on the robot's clock: on the line, however far the
        # tracker's clock is from the robot's (the identification fits that offset).
        values[:, k] = a + b * stamps_s[window]
        speeds = np.zeros_like(values)
        speeds[:, k] = b
        tied_q.append(values)
        tied_dq.append(speeds)
    order = np.concatenate([np.flatnonzero(w) for w in windows])
    stamps_ns = np.round(readings[order, 0]).astype(np.int64) + origin_ns
    return PairedSweep(number, sweep.joint, stamps_ns, np.vstack(tied_q), np.vstack(tied_dq), p[order], offset_s)
