"""The identification node's decisions, free of ROS: readings and poses collected for the campaign's plan,
the campaign complete, a calibration identified; events in, actions out.

Its node feeds it the plan, readings, tied poses, and for continuous sweeps the stream's batches, the joint
states and the sweeps' starts and ends; ticks (with the time), and what a restart recovers from the
campaign's bag; it answers with the actions to take: identify, publish the calibration,
publish the status, log a line, answer a request.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import groupby
from pathlib import Path

import numpy as np
import yaml

from scara_cpa_ros.data.tied_points import TiedPoints
from scara_cpa_ros.errors import ScaraCpaError, SweepEventError
from scara_cpa_ros.files import load_yaml
from scara_cpa_ros.identification.calibration_document import CalibrationDocument, QuarantinedPoint
from scara_cpa_ros.identification.identify import Identification
from scara_cpa_ros.identification.quarantine import identify_with_joint_errors
from scara_cpa_ros.identification.status import CalibrationStatus, Counts, Phase
from scara_cpa_ros.identification.sweep_stream import SweepStream, campaign_points
from scara_cpa_ros.sequencing.continuous import SweepEvent
from scara_cpa_ros.sequencing.plan import Plan
from scara_cpa_ros.sequencing.plan_file import campaign_id_of, plan_from_document
from scara_cpa_ros.status import Answer, Level, Log
from scara_cpa_ros.topics import SEQUENCER_SWEEP

EARLY = 10_000
"""Readings and poses kept from before the plan arrives (a streaming tracker must not fill memory)."""
COLLECTING_PERIOD_NS = 500_000_000
"""A `collecting` status at most this often while points come in."""
STREAM_GRACE_NS = 500_000_000
"""The last sweep's end in, its stream's last batches and joint states may still be on their way (they come
on other topics, and a loaded node takes them late): identified once neither an end nor a batch has come
for this long, at the first joint state or tick after it..."""
STREAM_WAIT_LIMIT_NS = 30_000_000_000
"""...or this long after the last end came, were the stream never to fall silent (a tracker left streaming);
a restarted node also waits, this long at most, for the campaign's bag to hold each sweep to its end."""
COVARIANCE_WAIT_NS = 2_000_000_000
"""Every point in, a stated covariance still missing (readings that carry one weight the fit): waited for
this long, then the points are identified unweighted, with a WARN."""
BAG_READ_PERIOD_NS = 500_000_000
"""A restarted node reads its campaign's bag again at most this often while the bag is behind the stream."""
SILENCE_NS = 10_000_000_000
"""A node given its campaign's bag that has heard no plan, or no new point, for this long while the campaign is
not complete reads the bag, and again after each such silence: what reached the recorder and not this node is
taken from there. A participant started in place of a killed one is matched, yet may hear nothing (Fast DDS
2.14's shared memory after a SIGKILL; a restarted identification node, once in some 20 killed-node campaigns)."""


@dataclass(frozen=True)
class Identify:
    """Every planned point is in: identify now (collector.identify)."""


@dataclass(frozen=True)
class ReadBag:
    """A restarted node: read the campaign's bag again (collector.top_up) before identifying."""


@dataclass(frozen=True)
class PublishCalibration:
    identification: Identification
    document: CalibrationDocument


@dataclass(frozen=True)
class Recovery:
    """What a restarted node found in its campaign's bag so far: the plan recorded, the tied points and the
    continuous sweeps' stream, or why nothing could be read (no `tied` and no `problem`: the bag holds no
    campaign data yet)."""

    source: str
    plan_text: str = ""
    tied: TiedPoints | None = None
    problem: str | None = None
    stream: SweepStream | None = None
    recording: bool = False
    """The bag is still being written (no metadata.yaml yet): a campaign under way."""


Action = CalibrationStatus | Log | Identify | ReadBag | PublishCalibration | Answer


@dataclass(frozen=True)
class _Reading:
    stamp_ns: int
    frame_id: str
    p_tracker: tuple[float, float, float]


@dataclass(frozen=True)
class _Pose:
    sweep: int
    stamp_ns: int
    q: tuple[float, ...]
    approach: tuple[float, ...]
    travel: tuple[float, ...]


class Collector:
    """Pairs readings with poses for the plan, identifies once every stop has its point (or was
    quarantined), and keeps the counts every status carries."""

    def __init__(
        self,
        method: str,
        source: str,
        identify_when_complete: bool = True,
        write: Callable[[CalibrationDocument], str | None] | None = None,
        joint_errors: int | None = 0,
        bag_given: bool = False,
    ) -> None:
        """`write` keeps the calibration (a file) before it is published, or says why it cannot; `joint_errors`
        the terms beyond geometry asked for (quarantine.joint_error_order); `bag_given`, the node can read its
        campaign's bag (recover_from)."""
        self.method = method
        self.bag_given = bag_given
        self.joint_errors = joint_errors
        self.source = source
        self.when_complete = identify_when_complete
        self._write = write
        self.plan: Plan | None = None
        self.joint_names: tuple[str, ...] = ()
        self.tied: TiedPoints | None = None
        self.stream: SweepStream | None = None
        """A plan's continuous sweeps: their readings, joint states and events."""
        self._early_stream: deque[Callable[[SweepStream], object]] = deque(maxlen=EARLY)
        """What came for the stream before the plan did (a latched plan can be delivered late)."""
        self._swept_ns: int | None = None
        """When the last continuous sweep's end came."""
        self._batch_ns = 0
        self._failed_on: tuple[int, int, int] | None = None
        """The points an identification failed on."""
        """When the last batch of the stream came."""
        self.identification: Identification | None = None
        self.readings_received = 0
        self.repeats_received = 0
        self.joint_states_received = 0
        self._plan_text = ""
        self._recorded_campaign: str | None = None
        self._quarantined: dict[int, QuarantinedPoint] = {}
        """Stamp -> the calibration document's entry of each point quarantined."""
        self._early_readings: deque[_Reading] = deque(maxlen=EARLY)
        self._early_covariances: deque[tuple[int, np.ndarray]] = deque(maxlen=EARLY)
        self._covariance_wait_ns: int | None = None
        """Since when every point is in but some stated covariance is not."""
        self._unweighted_said = False
        self._early_poses: deque[_Pose] = deque(maxlen=EARLY)
        self._state = CalibrationStatus(Phase.WAITING, Level.OK, self._counts(), "starting")
        self._collecting_ns: int | None = None
        self._identify_asked = False
        """An Identify is on its way: the completeness rule asks once per batch of events."""
        self._bag_behind = False
        """Started again mid-campaign: what the node missed is in the bag, read again until it holds every
        sweep to its end (what the recorder took last may not be on disk yet)."""
        self._bag_read_ns: int | None = None
        self._bag_problem: str | None = None
        self._finished_bag_said = False
        self._heard: tuple[tuple[int, int, int] | None, int] | None = None
        """What the node held at the last change of it (_data, or None before a plan), and when."""

    # --- statuses -------------------------------------------------------------------------
    def _counts(self) -> Counts:
        overall = self.identification.residuals.overall if self.identification else None
        return Counts(
            self.method,
            overall.count if overall else len(self.tied or ()),
            len(self.plan) if self.plan is not None else 0,
            len(self.tied.quarantined) if self.tied else 0,
            self.readings_received,
            None if overall is None else overall.mean_m * 1e3,
            None if overall is None else overall.max_m * 1e3,
            self.joint_states_received,
        )

    def _set(self, phase: Phase, level: Level = Level.OK, detail: str = "") -> list[Action]:
        """The node's state, published now and repeated by tick; an ERROR in the log too."""
        self._state = CalibrationStatus(phase, level, self._counts(), detail)
        return [self._state, *([Log(level, self._state.message)] if level == Level.ERROR else [])]

    def notice(self, level: Level, text: str) -> CalibrationStatus:
        """An event's status (not repeated): a reading set aside, a recovery, a warning."""
        return CalibrationStatus(self._state.phase, level, self._counts(), notice=text)

    def waiting(self) -> list[Action]:
        return self._set(Phase.WAITING, detail="waiting for the campaign's plan and points")

    def tick(self, now_ns: int) -> list[Action]:
        """The last state again, with the counts of now; an identification that waited for the stream; the bag
        read after a silence (SILENCE_NS)."""
        return [self._recounted(), *self.after_sweeps(now_ns), *self._after_silence(now_ns)]

    def _after_silence(self, now_ns: int) -> list[Action]:
        if not self.bag_given or self.identification is not None or self._complete():
            return []
        held = self._data() if self.tied is not None else None
        if self._heard is None or self._heard[0] != held:
            self._heard = (held, now_ns)
            return []
        if now_ns - self._heard[1] < SILENCE_NS:
            return []
        self._heard = (held, now_ns)  # the next read after the next silence
        return [ReadBag()]

    def _complete(self) -> bool:
        """Every stop in, every sweep's end in."""
        return self._stops_in() and (self.stream is None or self.stream.complete)

    def _stops_in(self) -> bool:
        """Every stop of the plan tied or quarantined."""
        if self.tied is None or self.plan is None:
            return False
        return len(self.tied) + len(self.tied.quarantined) >= len(self.plan)

    def after_sweeps(self, now_ns: int) -> list[Action]:
        """Once the last sweep's end is in, whether its grace is over (events of its stream no longer come); once
        every point is in, whether the wait for a missing stated covariance is. Asked at each tick and after each
        batch of joint states and stream (not at each message: a check costs more than a joint state)."""
        waiting = self._swept_ns is not None or self._covariance_wait_ns is not None
        return self._check_complete(now_ns) if waiting else []

    def _recounted(self) -> CalibrationStatus:
        """The last state with the counts of now, kept as the state."""
        self._state = CalibrationStatus(self._state.phase, self._state.level, self._counts(), self._state.detail)
        return self._state

    # --- events ---------------------------------------------------------------------------
    def plan_received(self, now_ns: int, text: str, recovery: Recovery | None = None) -> list[Action]:
        """The campaign's plan as the sequencer publishes it (only the first counts); `recovery`, what a
        restart found in the campaign's bag."""
        if self.plan is not None:
            return []
        try:
            self.plan, self.joint_names = plan_from_document(load_yaml(text), Path("/sequencer/plan"))
        except (ScaraCpaError, yaml.YAMLError) as error:
            return self._set(Phase.FAILED, Level.ERROR, f"the campaign's plan is unusable: {error}")
        self._plan_text = text
        self.tied = TiedPoints(self.plan.joint_types)
        out: list[Action] = []
        if self.plan.continuous:
            self.stream = SweepStream(self.plan, self.joint_names, campaign_id_of(text))
            for replay in self._early_stream:
                reason = replay(self.stream)
                if isinstance(reason, str):
                    out.append(self.notice(Level.WARN, reason))
        self._early_stream.clear()
        out += self._recover(recovery) if recovery is not None else []
        while self._early_poses:
            early = self._early_poses.popleft()
            out += self.pose(now_ns, early.sweep, early.stamp_ns, early.q, early.approach, early.travel)
        while self._early_readings:
            reading = self._early_readings.popleft()
            out += self._add_reading(now_ns, reading.stamp_ns, reading.frame_id, reading.p_tracker)
        while self._early_covariances:
            out += self.covariance(now_ns, *self._early_covariances.popleft())
        return out + self._set(Phase.COLLECTING) + self._check_complete(now_ns)

    def top_up(self, now_ns: int, recovery: Recovery) -> list[Action]:
        """What the campaign's bag holds now, read again before a restarted node identifies: the readings
        streamed before its own subscriptions were matched (a reading it holds already is kept once). The node
        identifies once the bag holds every sweep to its end, or the wait is over (STREAM_WAIT_LIMIT_NS). Before
        any plan was heard (SILENCE_NS), the bag's plan and points, if it holds them and is still being written."""
        if self.plan is None:
            silence = f"no plan heard in {SILENCE_NS / 1e9:g} s"
            if recovery.plan_text and recovery.recording:
                text = f"{silence}: the plan and points taken from {recovery.source}"
                return [self.notice(Level.WARN, text), *self.plan_received(now_ns, recovery.plan_text, recovery)]
            if recovery.plan_text and not self._finished_bag_said:  # another campaign's, maybe: never taken
                self._finished_bag_said = True
                text = f"{silence}, and {recovery.source} is a finished recording: not taken as this campaign's"
                return [self.notice(Level.WARN, text)]
            return []
        assert self.tied is not None
        out: list[Action] = []
        held = True
        if recovery.tied is None:
            if recovery.problem != self._bag_problem:
                out.append(self.notice(Level.WARN, f"{recovery.source} could not be read again: {recovery.problem}"))
            self._bag_problem, held = recovery.problem, False
        elif recovery.plan_text == self._plan_text:  # another campaign's bag was said so when the node recovered
            tied, swept = self._merge(recovery)
            if tied or swept:
                out.append(Log(Level.OK, f"topped up from {recovery.source}: {tied} tied points and {swept} "
                                         "continuous readings that had not reached this node"))  # fmt: skip
            ours, theirs = self.stream, recovery.stream
            held = ours is None or (theirs is not None and theirs.holds_ends_of(ours))
        if not self._complete():
            return out + self._check_complete(now_ns)  # read after a silence, the campaign under way
        # A stopped plan's points are all in once identified (the bag is read once); a stream's may not be.
        waited = self.stream is None or self._swept_ns is None or now_ns - self._swept_ns >= STREAM_WAIT_LIMIT_NS
        self._bag_behind = not (held or waited)
        if not held and waited and self.stream is not None:
            text = (
                f"{recovery.source} did not hold every sweep to its end within "
                f"{STREAM_WAIT_LIMIT_NS / 1e9:g} s of the last: identified from what this node holds"
            )
            out.append(self.notice(Level.WARN, text))
        return out + self._check_complete(now_ns)

    def _merge(self, recovery: Recovery) -> tuple[int, int]:
        """The recovered tied points and stream kept here too: how many of each were new."""
        assert self.tied is not None and recovery.tied is not None
        before = len(self.tied)
        self.tied.merge(recovery.tied)
        new = self.stream.merge(recovery.stream) if recovery.stream is not None and self.stream is not None else 0
        return len(self.tied) - before, new

    def _recover(self, recovery: Recovery) -> list[Action]:
        assert self.tied is not None
        if recovery.tied is None:
            self._bag_behind = True  # it may be readable once the recorder has written more
            if recovery.problem is None:
                return []  # no campaign data in it yet: a campaign just begun
            return [self.notice(Level.WARN, f"nothing recovered from {recovery.source}: {recovery.problem}")]
        if recovery.plan_text != self._plan_text:
            ids = f"campaign {campaign_id_of(recovery.plan_text)}, not {campaign_id_of(self._plan_text)}"
            text = f"{recovery.source} is from another campaign (its plan differs; {ids}): not used"
            return [self.notice(Level.WARN, text)]
        _, new = self._merge(recovery)
        self._bag_behind = True
        swept = f" and {new} continuous readings" if recovery.stream is not None and self.stream is not None else ""
        return [
            self.notice(Level.OK, f"recovered {len(self.tied)} points{swept} from {recovery.source}"),
            Log(Level.OK, f"recovered {len(self.tied)} tied points{swept} from {recovery.source}"),
        ]

    def reading(
        self, now_ns: int, stamp_ns: int, frame_id: str, p_tracker: Sequence[float] | np.ndarray
    ) -> list[Action]:
        self.readings_received += 1
        if self.tied is None:
            x, y, z = p_tracker
            self._early_readings.append(_Reading(stamp_ns, frame_id, (float(x), float(y), float(z))))
            return []
        return self._add_reading(now_ns, stamp_ns, frame_id, p_tracker)

    def _add_reading(
        self, now_ns: int, stamp_ns: int, frame_id: str, p_tracker: Sequence[float] | np.ndarray
    ) -> list[Action]:
        # Kept lean: a tracker streaming at kHz rates calls it for every reading.
        tied = self.tied
        assert tied is not None
        if tied.has_reading(stamp_ns):
            self.repeats_received += 1  # DDS may deliver a latched history again: counted apart
        reason = tied.add_reading(stamp_ns, frame_id, p_tracker, now_ns)
        if reason:
            return [self.notice(Level.WARN, reason)]
        return self._check_complete(now_ns) if tied.is_paired(stamp_ns) else []  # its pose came first

    def covariance(self, now_ns: int, stamp_ns: int, covariance: np.ndarray) -> list[Action]:
        """The covariance the tracker states for the reading of this stamp (/laser_tracker/point_covariance)."""
        if self.tied is None:
            self._early_covariances.append((stamp_ns, np.asarray(covariance, dtype=float)))
            return []
        reason = self.tied.add_covariance(stamp_ns, covariance)
        return [self.notice(Level.WARN, reason)] if reason else self._check_complete(now_ns)

    def pose(
        self,
        now_ns: int,
        sweep: int,
        stamp_ns: int,
        q: Sequence[float],
        approach: Sequence[float] = (),
        travel: Sequence[float] = (),
    ) -> list[Action]:
        """A reading's tied pose, from /calibration/sweep_<sweep>/pose (its velocity, each joint's approach; its
        effort, each joint's travel since its last reversal)."""
        if self.tied is None:
            self._early_poses.append(_Pose(sweep, stamp_ns, tuple(float(v) for v in q), tuple(map(float, approach)),
                                           tuple(map(float, travel))))  # fmt: skip
            return []
        reason = self.tied.add_pose(stamp_ns, sweep, q, approach, travel)
        return [*([self.notice(Level.WARN, reason)] if reason else []), *self._check_complete(now_ns)]

    def joint_state(self, names: Sequence[str], stamp_ns: int, position: Sequence[float]) -> list[Action]:
        """A joint state on /joint_states (kept for a plan's continuous sweeps; matched by
        name). The first is an event: the campaign starts a continuous plan once the node takes them
        (msg_docs/topics.md)."""
        self.joint_states_received += 1
        if self.stream is not None:
            self.stream.joint_state(names, stamp_ns, position)
        elif self.plan is None:
            self._early_stream.append(lambda stream: stream.joint_state(list(names), stamp_ns, list(position)))
        return [self._recounted()] if self.joint_states_received == 1 else []

    def stream_batch(self, now_ns: int, stamps_ns: np.ndarray, p_tracker: np.ndarray, frame_id: str) -> list[Action]:
        """A batch of the tracker's continuous mode (/laser_tracker/stream), arrived at now_ns."""
        self.readings_received += len(stamps_ns)
        self._batch_ns = now_ns
        if self.stream is None:
            if self.plan is None:
                self._early_stream.append(lambda stream: stream.batch(stamps_ns, p_tracker, frame_id))
            return []
        reason = self.stream.batch(stamps_ns, p_tracker, frame_id)
        return [self.notice(Level.WARN, reason)] if reason else []

    def sweep_event(self, now_ns: int, text: str) -> list[Action]:
        """A continuous sweep's start or end (/sequencer/sweep)."""
        try:
            event = SweepEvent.decode(text, f"a {SEQUENCER_SWEEP} message")
        except SweepEventError as error:
            return [self.notice(Level.WARN, f"{error}; set aside")]
        if self.stream is None:
            if self.plan is None:
                self._early_stream.append(lambda stream: stream.event(event))
            return []
        reason = self.stream.event(event)
        return [*([self.notice(Level.WARN, reason)] if reason else []), *self._check_complete(now_ns)]

    def recorded(
        self, plan: Plan, tied: TiedPoints, stream: SweepStream | None = None, campaign_id: str | None = None
    ) -> list[Action]:
        """A campaign (of `campaign_id`) read from its bag: identified at once."""
        self.plan, self.tied, self.stream, self._recorded_campaign = plan, tied, stream, campaign_id
        return [*(self.notice(Level.WARN, reason) for reason in tied.set_aside), Identify()]

    def _check_complete(self, now_ns: int) -> list[Action]:
        if self.tied is None or self.plan is None or self.identification is not None:
            return []
        count = len(self.tied)
        swept = self.stream is None or self.stream.complete
        if swept and self.stream is not None:
            self._swept_ns = self._swept_ns if self._swept_ns is not None else now_ns
            quiet = now_ns - max(self._swept_ns, self._batch_ns) >= STREAM_GRACE_NS
            swept = quiet or now_ns - self._swept_ns >= STREAM_WAIT_LIMIT_NS
        if self._stops_in() and swept and self.when_complete:
            if self._identify_asked or self._failed_on == self._data():
                return []  # asked already, or failed on these very points: one ERROR, not one an event
            missing = self.tied.covariances_missing
            unweighted: list[Action] = []
            if missing and not self._unweighted_said:
                self._covariance_wait_ns = now_ns if self._covariance_wait_ns is None else self._covariance_wait_ns
                if now_ns - self._covariance_wait_ns < COVARIANCE_WAIT_NS:
                    return []  # the stated covariance of a last reading may still be on its way
                self._unweighted_said = True
                text = f"{missing} points came without the covariance their tracker states: the fit is unweighted"
                unweighted = [self.notice(Level.WARN, text)]
            if self._bag_behind:
                if self._bag_read_ns is not None and now_ns - self._bag_read_ns < BAG_READ_PERIOD_NS:
                    return unweighted
                self._bag_read_ns = now_ns
                return [*unweighted, ReadBag()]
            self._identify_asked = True
            return [*unweighted, Identify()]
        if count and (self._collecting_ns is None or now_ns - self._collecting_ns > COLLECTING_PERIOD_NS):
            self._collecting_ns = now_ns
            return self._set(Phase.COLLECTING)
        return []

    def identify_request(self) -> list[Action]:
        """An operator's request to identify now with the points so far; answered."""
        if self.tied is None or not (len(self.tied) or (self.stream is not None and self.stream.readings)):
            return [Answer(False, "no tied points yet: nothing to identify")]
        out = self.identify()
        done = any(isinstance(a, PublishCalibration) for a in out)
        message = "identified" if done else "identification failed: see /calibration/status"
        return [*out, Answer(done, message)]

    def _data(self) -> tuple[int, int, int]:
        """What the points so far are: the tied ones, the quarantined ones, the stream's readings."""
        assert self.tied is not None
        return len(self.tied), len(self.tied.quarantined), self.stream.readings if self.stream is not None else 0

    def identify(self) -> list[Action]:
        """Identifies from the good points (see _identify); a failure is not tried again on its own until new
        points come."""
        out = self._identify()
        self._failed_on = None if any(isinstance(a, PublishCalibration) for a in out) else self._data()
        return out

    def _identify(self) -> list[Action]:
        """Identifies from the good points: those a sweep check names, and the outliers the fit finds,
        are quarantined with the reason; the calibration is written (if asked) before it is published."""
        assert self.tied is not None
        self._identify_asked = False
        points, stamps, problems = campaign_points(self.tied, self.stream, set(self._quarantined))
        out: list[Action] = [self.notice(Level.WARN, problem) for problem in problems]
        if points is None:
            why = "".join(f"; {problem}" for problem in problems)
            return out + self._set(Phase.FAILED, Level.ERROR, f"no calibration published: no tied points{why}")
        outcome = identify_with_joint_errors(points, self.method, self.joint_errors)
        for reason, group in groupby(outcome.quarantined, key=lambda q: q.reason):
            named = [QuarantinedPoint.of(q, stamps) for q in group]
            self.tied.quarantine_stamps([p.stamp_ns for p in named if p.stamp_ns is not None], reason)
            self._quarantined |= {p.stamp_ns: p for p in named if p.stamp_ns is not None}
            out.append(self.notice(Level.WARN, f"quarantined {len(named)} points: {reason}"))
        if outcome.identification is None:
            why = "".join(f"; {problem}" for problem in problems)
            return out + self._set(Phase.FAILED, Level.ERROR, f"no calibration published: {outcome.failure}{why}")
        self.identification = result = outcome.identification
        campaign_id = campaign_id_of(self._plan_text) if self._plan_text else self._recorded_campaign
        document = CalibrationDocument.of(result, self.source, list(self._quarantined.values()), (), campaign_id)
        problem = None if self._write is None else self._write(document)
        not_written = "" if problem is None else f"; the calibration file was not written: {problem}"
        if problem is not None:
            out.append(Log(Level.ERROR, not_written.removeprefix("; ")))
        out.append(PublishCalibration(result, document))
        out += [self.notice(Level.WARN, warning) for warning in document.warnings]
        unused = len(self.tied.readings_without_pose)
        note = f"; {unused} readings without a pose not used" if unused else ""
        out += self._set(Phase.CALIBRATED, Level.WARN if problem else Level.OK, note + not_written)
        count = result.residuals.overall.count
        return [*out, Log(Level.OK, f"calibration published ({self.method}, {count} points)")]
