"""The tracker driver contract (msg_docs/tracker_driver.md), clause by clause, on what a probe observed."""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from scara_cpa_ros.checks.verdict import Clause
from scara_cpa_ros.errors import StatusError
from scara_cpa_ros.frames import TRACKER_FRAME
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.status import Level, StatusReport, TrackerStatus
from scara_cpa_ros.topics import measured_stamp_ns

REPLY_TIMEOUT_NS = 2 * NS_PER_S
READING_WAIT_NS = 2 * NS_PER_S
CLOCK_TOLERANCE_NS = NS_PER_S
RANGE_M = (0.1, 80.0)
"""What a laser tracker measures, m: a reading in millimetres falls outside."""


@dataclass
class Exchange:
    """One call of the measure service: when it was made and answered (ROS clock, ns), and the answer."""

    sent_ns: int
    replied_ns: int | None = None
    success: bool | None = None
    message: str = ""


@dataclass
class Reading:
    received_ns: int
    stamp_ns: int
    frame_id: str
    p: np.ndarray


@dataclass
class Status:
    received_ns: int
    level: Level
    message: str
    values: dict[str, str]


@dataclass
class TrackerObservation:
    """Everything a probe saw of a tracker driver while it called the measure service."""

    service_found: bool
    exchanges: list[Exchange] = field(default_factory=list)
    readings: list[Reading] = field(default_factory=list)
    statuses: list[Status] = field(default_factory=list)


def _readings_of(obs: TrackerObservation, stamp: int) -> list[Reading]:
    return [r for r in obs.readings if r.stamp_ns == stamp]


def _successes(obs: TrackerObservation) -> list[tuple[Exchange, int, int]]:
    """The successful replies that carry the reading's stamp: each exchange, when it was answered (ns) and the
    stamp it gave."""
    out = []
    for e in obs.exchanges:
        stamp = measured_stamp_ns(e.message)
        if e.success and e.replied_ns is not None and stamp is not None:
            out.append((e, e.replied_ns, stamp))
    return out


def _service(obs: TrackerObservation) -> Clause:
    seen = "served" if obs.service_found else "not served within 10 s"
    return Clause(1, "service", obs.service_found, f"/laser_tracker/measure {seen}")


def _reply(obs: TrackerObservation) -> Clause:
    replies = [(e, e.replied_ns) for e in obs.exchanges if e.replied_ns is not None]
    answered = [e for e, _ in replies]
    slow = [e for e, replied in replies if replied - e.sent_ns > REPLY_TIMEOUT_NS]
    passed = bool(answered) and len(answered) == len(obs.exchanges) and not slow
    return Clause(2, "reply", passed, f"{len(answered)} of {len(obs.exchanges)} calls answered, {len(slow)} after 2 s")


def _success_reply(obs: TrackerObservation) -> Clause:
    succeeded = [e for e in obs.exchanges if e.success]
    bad = [e for e in succeeded if measured_stamp_ns(e.message) is None]
    example = f", e.g. {bad[0].message!r}" if bad else ""
    seen = f"{len(succeeded)} successes, {len(bad)} without 'measured stamp_ns=<ns>'{example}"
    return Clause(3, "success reply", bool(succeeded) and not bad, seen)


def _one_reading(obs: TrackerObservation) -> Clause:
    successes = _successes(obs)
    counts = sorted({len(_readings_of(obs, stamp)) for _, _, stamp in successes})
    late = [e for e, replied, stamp in successes for r in _readings_of(obs, stamp)
            if r.received_ns > replied + READING_WAIT_NS]  # fmt: skip
    seen = f"readings per success: {counts or 'none'}; {len(late)} more than 2 s after the reply"
    return Clause(4, "one reading per success", counts == [1] and not late, seen)


def _tied(obs: TrackerObservation) -> list[Reading]:
    return [r for _, _, stamp in _successes(obs) for r in _readings_of(obs, stamp)]


def _frame(obs: TrackerObservation) -> Clause:
    others = sorted({r.frame_id for r in _tied(obs)} - {TRACKER_FRAME})
    seen = f"frame_id {others[0]!r}, not {TRACKER_FRAME!r}" if others else f"frame_id {TRACKER_FRAME!r}"
    return Clause(5, "frame", bool(_tied(obs)) and not others, seen)


def _units(obs: TrackerObservation) -> Clause:
    points = np.array([r.p for r in _tied(obs)]).reshape(-1, 3)
    if not len(points) or not np.all(np.isfinite(points)):
        return Clause(6, "units", False, "no reading, or one not finite")
    distance = np.linalg.norm(points, axis=1)
    passed = bool(np.all((distance >= RANGE_M[0]) & (distance <= RANGE_M[1])))
    seen = f"readings {distance.min():.4g} to {distance.max():.4g} m from the tracker ({RANGE_M[0]}-{RANGE_M[1]:g} m)"
    return Clause(6, "units", passed, seen)


def _stamps(obs: TrackerObservation) -> Clause:
    successes = _successes(obs)
    stamps = [stamp for _, _, stamp in successes]
    off = [e for e, replied, stamp in successes if abs(stamp - replied) > CLOCK_TOLERANCE_NS]
    increasing = all(b > a for a, b in itertools.pairwise(stamps))
    seen = f"{len(off)} stamps more than 1 s off the ROS clock, {'' if increasing else 'not '}increasing"
    return Clause(7, "stamps", bool(stamps) and not off and increasing, seen)


def _failure_reply(obs: TrackerObservation) -> Clause:
    failed = [e for e in obs.exchanges if e.replied_ns is not None and e.success is False]
    bad = [e for e in failed if not e.message.strip() or measured_stamp_ns(e.message) is not None]
    seen = f"{len(failed)} failures, {len(bad)} without a reason or with a stamp"
    return Clause(8, "failure reply", not bad, seen)


def _is_tracker_status(status: Status) -> bool:
    try:
        TrackerStatus.from_report(StatusReport(status.level, status.message, status.values))
    except StatusError:
        return False
    return True


def _status(obs: TrackerObservation) -> Clause:
    without = [s for s in obs.statuses if not _is_tracker_status(s)]
    seen = (f"{len(obs.statuses)} statuses for {len(obs.exchanges)} requests, {len(without)} without readings and "
            "lost as decimal counts")  # fmt: skip
    return Clause(9, "status", len(obs.statuses) >= len(obs.exchanges) > 0 and not without, seen)


def tracker_clauses(obs: TrackerObservation) -> list[Clause]:
    """Each clause of the contract, passed or failed, with what was seen."""
    return [check(obs) for check in (_service, _reply, _success_reply, _one_reading, _frame, _units, _stamps,
                                     _failure_reply, _status)]  # fmt: skip


@dataclass(frozen=True)
class TrackerFigures:
    readings: int
    std_m: np.ndarray
    """(3,) standard deviation of the readings per axis."""
    spread_m: float
    """Largest distance of a reading to their mean."""
    latency_median_s: float
    latency_max_s: float


def tracker_figures(obs: TrackerObservation) -> TrackerFigures | None:
    """Noise of the readings of a still target, and reply latency; None without two readings."""
    tied = np.array([r.p for r in _tied(obs)])
    latencies = np.array([(e.replied_ns - e.sent_ns) / NS_PER_S for e in obs.exchanges if e.replied_ns is not None])
    if len(tied) < 2 or not len(latencies):
        return None
    mean = tied.mean(axis=0)
    return TrackerFigures(len(tied), tied.std(axis=0, ddof=1), float(np.linalg.norm(tied - mean, axis=1).max()),
                          float(np.median(latencies)), float(latencies.max()))  # fmt: skip
