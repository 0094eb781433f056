"""A continuous sweep on the robot: its out-and-back trajectory, and the start and end the sequencer publishes."""

from __future__ import annotations

import json
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np

from scara_cpa_ros.errors import SweepEventError
from scara_cpa_ros.model.vector_model import REVOLUTE
from scara_cpa_ros.robot.description import RobotDescription, RobotJoint
from scara_cpa_ros.robot.trajectory import Point
from scara_cpa_ros.sequencing.plan import ContinuousSweep
from scara_cpa_ros.stamps import NS_PER_S

RAMP_ACCELERATION_RATIO = 0.25
"""The ramps to and from a sweep's speed take this fraction of the joint's acceleration limit: gentle on
the arm (a vibration would blur the first readings at speed) and well within a controller that checks
each segment against a rest-to-rest move (scara_sim does: that allows up to half)."""
LEAD_S = 0.3
"""The sweep's trajectory starts this long after it is commanded: the tracker streams the robot at rest
first (the pairing finds the motion's start in the readings), and the command reaches the controller."""
GAP_S = 0.05
"""A gap in the stream's stamps at least this long: the stream was off (between two sweeps: the move to the
next start, its settling and dwell) or broke (a beam break, readings lost)."""
STREAM_QUIET_S = 1.0
"""The stream switched off, its last batches may still be on their way: the sweep is judged once its
readings span it, or once no batch has come for this long."""
APPROACH_RAD = float(np.deg2rad(1.0))
"""How far each joint a sweep holds still is moved away before its start pose is approached: well beyond the
travel in which a joint takes up its rest error (sim.motion: 0.11 deg), so that each sweep (and each run of
it swept again) comes to rest afresh in each held joint, as every stop does, and no two sweeps of a range
share a held joint's rest error (a joint commanded to stay where it is keeps the error it has)."""
APPROACH_M = 1e-3
"""The same for a prismatic joint."""
FORMAT = "scara_cpa_ros/sweep_event"
FORMAT_VERSION = 1


def ramp_length(sweep: ContinuousSweep, joint: RobotJoint) -> float:
    """How far the joint travels beyond `low` and `high` to reach the sweep's speed and to stop again."""
    return sweep.speed**2 / (2.0 * RAMP_ACCELERATION_RATIO * joint.acceleration)


def start_pose(sweep: ContinuousSweep, joint: RobotJoint) -> np.ndarray:
    """Where the sweep starts and ends, at rest: its ramp's length below `low`, the other joints at home."""
    pose: np.ndarray = sweep.ends(ramp_length(sweep, joint))[0]
    return pose


def approach_away(joint_type: str) -> float:
    """How far below its value a held joint is approached from (APPROACH_RAD or APPROACH_M)."""
    return APPROACH_RAD if joint_type == REVOLUTE else APPROACH_M


def approach_pose(sweep: ContinuousSweep, robot: RobotDescription) -> np.ndarray:
    """Where the robot goes before the sweep's start pose: that pose with each held joint approach_away below
    it, so that every held joint comes to its value travelling in the positive direction, as the
    identification takes it (its lost motion one way; a plan that leaves no room is refused:
    sequencing.feasibility)."""
    pose = start_pose(sweep, robot.joints[sweep.joint - 1])
    for k, joint in enumerate(robot.joints):
        if k != sweep.joint - 1:
            pose[k] -= approach_away(joint.type)
    return pose


def sweep_trajectory(sweep: ContinuousSweep, joint: RobotJoint) -> list[Point]:
    """From rest at the start pose: up to speed at `low`, constant speed to `high`, to rest beyond it, and the
    same back; times from the trajectory's start (s), constant accelerations on the ramps (a cubic spline
    through these points is exactly that profile)."""
    k = sweep.joint - 1
    ramp_s = sweep.speed / (RAMP_ACCELERATION_RATIO * joint.acceleration)
    at_speed_s = (sweep.high - sweep.low) / sweep.speed
    ramp = ramp_length(sweep, joint)
    legs = [(ramp_s, sweep.low, 1.0), (at_speed_s, sweep.high, 1.0), (ramp_s, sweep.high + ramp, 0.0),
            (ramp_s, sweep.high, -1.0), (at_speed_s, sweep.low, -1.0), (ramp_s, sweep.low - ramp, 0.0)]  # fmt: skip
    points: list[Point] = []
    time = 0.0
    for duration, value, direction in legs:
        time += duration
        q, v = np.array(sweep.home, dtype=float), np.zeros(len(sweep.home))
        q[k], v[k] = value, direction * sweep.speed
        points.append((time, q, v, None))
    return points


class Event(Enum):
    START = "start"
    """The trajectory is commanded; stamp_ns: the instant it starts (its header stamp)."""
    END = "end"
    """The robot is still again at the start pose, or the sweep was cut short; stamp_ns: that instant."""


@dataclass(frozen=True)
class SweepEvent:
    """The start or the end of a plan's continuous sweep (/sequencer/sweep): which readings and joint states
    belong to it. Stamps on the robot's clock, ns."""

    campaign_id: str
    sweep: int
    """1-based, in the plan's order of continuous sweeps."""
    joint: int
    event: Event
    stamp_ns: int
    complete: bool = True
    """For an end: whether the robot swept all of it (false: paused or aborted midway; not used)."""

    def encode(self) -> str:
        return json.dumps({"format": FORMAT, "format_version": FORMAT_VERSION, "campaign_id": self.campaign_id,
                           "sweep": self.sweep, "joint": self.joint, "event": self.event.value,
                           "stamp_ns": self.stamp_ns, "complete": self.complete})  # fmt: skip

    @classmethod
    def decode(cls, text: str, where: str) -> SweepEvent:
        """The event of a /sequencer/sweep message's text (`where` names it); a SweepEventError says what is wrong
        with it."""
        try:
            document: Any = json.loads(text)
        except json.JSONDecodeError as error:
            raise SweepEventError(f"{where}: not JSON ({error.msg})") from None
        if not isinstance(document, dict) or document.get("format") != FORMAT:
            raise SweepEventError(f"{where}: not a {FORMAT} document")
        if document.get("format_version") != FORMAT_VERSION:
            raise SweepEventError(
                f"{where}: format_version {document.get('format_version')!r}: this reads {FORMAT_VERSION}"
            )
        integers: dict[str, Any] = {name: document.get(name) for name in ("sweep", "joint", "stamp_ns")}
        bad = [n for n, v in integers.items() if not isinstance(v, int) or isinstance(v, bool) or v < 0]
        if bad or not isinstance(document.get("campaign_id"), str) or not isinstance(document.get("complete"), bool):
            what = ", ".join(bad) or "campaign_id or complete"
            raise SweepEventError(f"{where}: {what} missing or malformed (sweep, joint, stamp_ns: integers >= 0)")
        try:
            event = Event(document.get("event"))
        except ValueError:
            raise SweepEventError(f"{where}: event {document.get('event')!r} is neither start nor end") from None
        return cls(document["campaign_id"], integers["sweep"], integers["joint"], event, integers["stamp_ns"],
                   document["complete"])  # fmt: skip


class StreamWatch:
    """What the tracker streamed for one run of a sweep, as its batches come (their readings' stamps, on the
    tracker's clock, and when each came, on the robot's): whether the readings cover the run whole."""

    def __init__(self) -> None:
        self._first_ns: int | None = None
        """The first reading's stamp (tracker's clock)."""
        self._last_ns = 0
        self._heard_ns = 0
        self.broken: str | None = None
        """Why the stream is not whole (the first gap in its stamps), once it is known."""

    def batch(self, now_ns: int, stamps_ns: np.ndarray) -> None:
        """A batch of the stream, come at now_ns: its readings' stamps, in order."""
        if not len(stamps_ns):
            return
        self._heard_ns = now_ns
        stamps = np.asarray(stamps_ns, dtype=np.int64)
        before = np.r_[self._last_ns if self._first_ns is not None else stamps[0], stamps[:-1]]
        gap = int(np.max(stamps - before))
        if gap >= GAP_S * NS_PER_S and self.broken is None:
            self.broken = f"the stream broke: no reading for {gap / NS_PER_S:.2f} s"
        self._first_ns = int(stamps[0]) if self._first_ns is None else self._first_ns
        self._last_ns = max(self._last_ns, int(stamps[-1]))

    def verdict(self, now_ns: int, off_ns: int, needed_ns: int) -> str | None:
        """Once the stream is off (its reply came at off_ns): '' the run streamed whole, a reason it did not, None
        not known yet (batches may still be on their way). needed_ns: how long its readings must span."""
        if self.broken is not None:
            return self.broken
        span = self._last_ns - self._first_ns if self._first_ns is not None else 0
        if span >= needed_ns:
            return ""
        if now_ns - max(self._heard_ns, off_ns) < STREAM_QUIET_S * NS_PER_S:
            return None
        if self._first_ns is None:
            return "no reading streamed"
        needed = needed_ns / NS_PER_S
        return f"the stream stopped early: its readings span {span / NS_PER_S:.2f} s of {needed:.2f} s"
