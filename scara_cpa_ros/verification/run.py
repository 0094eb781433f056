"""The verifier's decisions, free of ROS: a pose test run of two passes, each stop measured by the
sequencer's state machine; events in, actions out.

Its node feeds it the calibration, joint states, readings, continuous batches, the tracker's measure
replies and ticks; it answers with the actions to take: command a stop (to the controller in the
nominal pass, through the compensator in the other), ask the tracker to measure, switch its
continuous mode, publish a measured stop, publish the status, log a line, publish the document.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.model.joint_correction import correct_joints
from scara_cpa_ros.model.vector_model import PRISMATIC, VectorModel
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.sequencing.continuous import GAP_S, STREAM_QUIET_S
from scara_cpa_ros.sequencing.sequencer import Action as StopAction
from scara_cpa_ros.sequencing.sequencer import CommandPose, RequestMeasurement, Sequencer, SwitchContinuous, TiePose
from scara_cpa_ros.sequencing.standstill import StoppedRobotRule
from scara_cpa_ros.sequencing.status import SequencerStatus, State
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.status import Level, Log
from scara_cpa_ros.topics import VERIFICATION_RESULT
from scara_cpa_ros.verification.document import VerificationDocument, summary_table
from scara_cpa_ros.verification.evaluation import Approach, attained_in_base, evaluate
from scara_cpa_ros.verification.positions import iso_positions
from scara_cpa_ros.verification.procedure import DEFAULT_BAND_M, DEFAULT_CYCLES, PASSES, PoseTest
from scara_cpa_ros.verification.status import DONE, WAITING, VerifierStatus

KEPT_READINGS = 2000
"""Readings kept by stamp, for the position of a stop tied to one of them."""
GAPPED_SPACINGS = 4
"""An approach's readings with a gap of this many of their spacings (and GAP_S) lost some: it is not recorded."""


@dataclass(frozen=True)
class PublishStop:
    """A measured stop of the pass: its reading's stamp and the nominal joints commanded."""

    pass_name: str
    stamp_ns: int
    q: tuple[float, ...]
    approach: tuple[float, ...] = ()
    """Each joint's direction of approach (sequencing.TiedStop.approach)."""
    travel: tuple[float, ...] = ()
    """Each joint's travel since its last reversal (sequencing.TiedStop.travel)."""


@dataclass(frozen=True)
class Finished:
    document: VerificationDocument


Action = CommandPose | RequestMeasurement | Log | VerifierStatus | SwitchContinuous | PublishStop | Finished


@dataclass(frozen=True)
class RunSettings:
    cycles: int = DEFAULT_CYCLES
    band_m: float = DEFAULT_BAND_M
    time_scale: float = 1.0
    """Robot seconds per wall second: stabilisation times are in the robot's seconds."""


def _gapped(command_ns: int, stamps_ns: np.ndarray) -> bool:
    """Whether an approach's readings, from its command, miss some: a gap of GAP_S and GAPPED_SPACINGS of
    their usual spacing (a beam break, or its mode switched off and on again)."""
    if len(stamps_ns) < 2:
        return False
    steps = np.diff(np.r_[command_ns, stamps_ns])
    return bool(steps.max() >= max(GAP_S * NS_PER_S, GAPPED_SPACINGS * float(np.median(steps[1:]))))


class PoseTestRun:
    """P1-P5 for `cycles` cycles, commanded with the nominal joints and then through the compensator, each
    stop measured as the sequencer measures one; the approaches of the first cycles recorded continuously."""

    def __init__(
        self,
        rule: StoppedRobotRule,
        settings: RunSettings,
        write: Callable[[VerificationDocument], str | None] | None = None,
    ) -> None:
        """`write` keeps the document (a file), or says why it cannot."""
        self.rule = rule
        self.settings = settings
        self._write = write
        self.phase = WAITING
        self.robot: RobotDescription | None = None
        self.test: PoseTest | None = None
        self.core: Sequencer | None = None
        self._model: VectorModel | None = None
        self._nominal: VectorModel | None = None
        self._goals: dict[str, np.ndarray] = {}
        self._q_nominal = np.zeros((0, 0))
        """(5, n) the nominal joints of P1-P5: what both passes command (the compensator corrects the second)."""
        self._pace_s: float | None = None
        self._approaches: list[Approach] = []
        self._readings: OrderedDict[int, np.ndarray] = OrderedDict()
        self._stream: list[tuple[np.ndarray, np.ndarray]] = []
        """Batches of continuous readings since the last tie: stamps (n,), ns, and positions (n, 3)."""
        self._streaming = False
        self._switch_request = 0
        """The last SwitchContinuous's: a reply to an older one is ignored."""
        self._stream_confirmed = False
        """The tracker said its continuous mode is on: a stream that stops then has broken (a beam break)."""
        self._heard_ns = 0
        """When the last batch came, or the mode was switched on."""
        self._restarted = False
        """The stream of the current approach was switched off and on again (once an approach at most)."""
        self._command_ns: int | None = None

    # --- set-up ---------------------------------------------------------------------------
    def waiting(self, source: str) -> list[Action]:
        return [self._status(Level.OK, f"waiting for a calibration on {source}")]

    def refused(self, reason: str) -> list[Action]:
        """A calibration it cannot verify (it waits for another)."""
        return [self._status(Level.ERROR, f"verification not run: {reason}")]

    def start(self, now_ns: int, model: VectorModel, robot: RobotDescription) -> list[Action]:
        """The test for the calibration's robot; a ScaraCpaError when the compensated joints of a position
        do not converge within the joint limits."""
        if self.phase != WAITING:
            return []  # one verification per run: a later calibration is for another
        positions = iso_positions(robot)
        nominal = robot.nominal_model()
        correction = correct_joints(model, nominal, positions.q)
        beyond = robot.outside_limits(correction.q).any(axis=1)
        if not correction.converged.all() or beyond.any():
            bad = [name for name, ok in zip(positions.names, correction.converged & ~beyond, strict=True) if not ok]
            raise ScaraCpaError(f"the compensated joints of {', '.join(bad)} do not converge within the joint limits")
        self.robot, self._model, self._nominal = robot, model, nominal
        self.test = PoseTest(positions, self.settings.cycles)
        self._q_nominal = positions.q
        self._goals = {"nominal": positions.q, "compensated": correction.q}
        shape = "square" if self._planar else "cube"
        line = (f"pose test of {robot.name}: P1-P5 in a {2 * positions.half_size_m * 1e3:.0f} mm {shape}, "
                f"{self.test.cycles} cycles, nominal then compensated")  # fmt: skip
        return [Log(Level.OK, line), *self._start_pass(now_ns, 0)]

    @property
    def _planar(self) -> bool:
        return self._model is not None and PRISMATIC not in self._model.joint_types

    @property
    def pass_name(self) -> str:
        return self.phase if self.phase in PASSES else PASSES[0]

    def _start_pass(self, now_ns: int, index: int) -> list[Action]:
        assert self.test is not None and self.robot is not None
        if self.core is not None:
            self._pace_s = self.core.pace_s()
        self.phase = PASSES[index]
        plan = self.test.plan(self._goals[self.phase], self.robot.joint_types)
        self.core = Sequencer(plan, self.rule.detector(self.robot.joint_types), self.rule.timing())
        out = self._set_streaming(now_ns, True)
        out += self._translate(now_ns, self.core.startup(now_ns))
        return out + self._translate(now_ns, self.core.start(now_ns))

    # --- events ---------------------------------------------------------------------------
    def joint_state(self, now_ns: int, stamp_ns: int, position: np.ndarray, velocity: np.ndarray) -> list[Action]:
        if self.core is None:
            return []
        return self._translate(now_ns, self.core.joint_state(now_ns, stamp_ns, position, velocity))

    def reading(self, now_ns: int, stamp_ns: int, p_tracker: np.ndarray) -> list[Action]:
        self._readings[stamp_ns] = np.asarray(p_tracker, dtype=float)
        while len(self._readings) > KEPT_READINGS:
            self._readings.popitem(last=False)
        return [] if self.core is None else self._translate(now_ns, self.core.reading(now_ns, stamp_ns))

    def stream(self, now_ns: int, stamps_ns: np.ndarray, p_tracker: np.ndarray) -> None:
        """A batch of continuous readings (n,) ns and (n, 3) m, come at now_ns; kept while the approaches are
        recorded."""
        if self._streaming:
            self._heard_ns = now_ns
            self._stream.append((stamps_ns, p_tracker))

    def measure_reply(self, now_ns: int, request: int, reading_stamp_ns: int | None, reason: str) -> list[Action]:
        if self.core is None:
            return []
        return self._translate(now_ns, self.core.measure_reply(now_ns, request, reading_stamp_ns, reason))

    def tick(self, now_ns: int, robot_ready: bool, tracker_ready: bool) -> list[Action]:
        if self.core is None:
            return []
        out = self._translate(now_ns, self.core.tick(now_ns, robot_ready, tracker_ready)) + self._watch(now_ns)
        if self.core.state != State.DONE:
            return out
        index = PASSES.index(self.phase) + 1
        return out + (self._start_pass(now_ns, index) if index < len(PASSES) else self._finish(now_ns))

    # --- what the stops' state machine asks, in the pose test's terms ---------------------
    def _translate(self, now_ns: int, actions: list[StopAction]) -> list[Action]:
        assert self.core is not None and self.test is not None
        out: list[Action] = []
        for action in actions:
            match action:
                case CommandPose():
                    # Both passes command the nominal joints; the core waits for the pass's goal.
                    if self._command_ns is None:
                        self._command_ns = now_ns
                    out.append(CommandPose(tuple(map(float, self._q_nominal[self.test.stop(self.core.stop)[1]]))))
                case TiePose(tied=tied):
                    out += self._tie(now_ns, tied.stop - 1, tied.stamp_ns, tied.approach, tied.travel)
                case SequencerStatus():
                    out.append(self._pass_status(action))
                case RequestMeasurement() | Log():
                    out.append(action)
        return out

    def _tie(
        self, now_ns: int, stop: int, reading_ns: int, approach: tuple[float, ...], travel: tuple[float, ...]
    ) -> list[Action]:
        assert self.test is not None and self._model is not None and self._nominal is not None
        assert self._command_ns is not None
        stamps = np.concatenate([t for t, _ in self._stream]) if self._stream else np.zeros(0, np.int64)
        points = np.concatenate([p for _, p in self._stream]) if self._stream else np.zeros((0, 3))
        command_ns = self._command_ns
        window = (stamps >= command_ns) & (stamps < reading_ns)
        if _gapped(command_ns, stamps[window]):
            window[:] = False  # its first entry into the band may be in the gap: its figures would be too good
        t_s = (stamps[window] - command_ns) / NS_PER_S * self.settings.time_scale
        p_stream = attained_in_base(self._model, self._nominal, points[window])
        p_base = attained_in_base(self._model, self._nominal, self._readings[reading_ns])[0]
        self._approaches.append(Approach(self.phase, stop, command_ns, reading_ns, p_base, t_s, p_stream))
        self._command_ns = None
        self._restarted = False
        later = stamps >= reading_ns
        self._stream = [(stamps[later], points[later])]
        commanded = tuple(map(float, self._q_nominal[self.test.stop(stop)[1]]))
        out: list[Action] = [PublishStop(self.phase, reading_ns, commanded, approach, travel)]
        if self._streaming and not (stop + 1 < len(self.test) and self.test.streamed(stop + 1)):
            out += self._set_streaming(now_ns, False)
        return out

    def _set_streaming(self, now_ns: int, on: bool) -> list[Action]:
        self._streaming, self._stream_confirmed, self._heard_ns = on, False, now_ns
        self._switch_request += 1
        if not on:
            self._stream.clear()
        return [SwitchContinuous(on, self._switch_request)]

    def _watch(self, now_ns: int) -> list[Action]:
        """A stream the tracker said is on that has brought nothing for STREAM_QUIET_S broke (a beam break):
        its mode is switched off and on again, once an approach, as its WARN tells an operator to."""
        quiet_ns = now_ns - self._heard_ns
        broken = self._streaming and self._stream_confirmed and quiet_ns >= STREAM_QUIET_S * NS_PER_S
        if self._restarted or not broken:
            return []
        self._restarted = True
        line = (f"the tracker's stream stopped (no reading for {quiet_ns / NS_PER_S:.1f} s): its continuous mode "
                "switched off and on again; the approach under way is not recorded")  # fmt: skip
        self._switch_request += 1
        off = SwitchContinuous(False, self._switch_request)
        return [Log(Level.WARN, line), off, *self._set_streaming(now_ns, True)]

    def continuous_reply(self, now_ns: int, request: int, success: bool, message: str) -> list[Action]:  # noqa: ARG002
        """The tracker's answer to SwitchContinuous `request`: a mode that did not switch costs the approaches'
        recording (a WARN), not the pose test (`now_ns` as every StopCore answer takes it: no timing here)."""
        if request != self._switch_request:
            return []
        if success:
            self._stream_confirmed = self._streaming
            return []
        state = "on" if self._streaming else "off"
        return [Log(Level.WARN, f"the tracker's continuous mode did not switch {state}: {message}: the approaches "
                                "are not recorded")]  # fmt: skip

    def _finish(self, now_ns: int) -> list[Action]:
        assert self.test is not None and self.robot is not None
        self.core = None
        self.phase = DONE
        out = self._set_streaming(now_ns, False)
        settings = self.settings
        document = evaluate(self.test, self._approaches, self._planar, settings.band_m, self.robot.name,
                            settings.time_scale)  # fmt: skip
        problem = None if self._write is None else self._write(document)
        if problem is not None:
            out.append(self._status(Level.ERROR, f"verification done, but {problem}"))
        done = self._status(Level.OK, f"done: verification published on {VERIFICATION_RESULT}")
        return [*out, Finished(document), Log(Level.OK, "verification done\n" + summary_table(document)), done]

    # --- statuses -------------------------------------------------------------------------
    def _progress(self) -> tuple[int, int, float | None]:
        """Stops measured in the whole test, its stops, and the time it has left at the pace so far."""
        per_pass = len(self.test) if self.test is not None else 0
        total = len(PASSES) * per_pass
        if self.phase == DONE:
            return total, total, 0.0
        if self.core is None:
            return 0, total, None
        later = (len(PASSES) - 1 - PASSES.index(self.phase)) * per_pass
        measured = total - later - (per_pass - self.core.stop)
        eta, pace = self.core.eta_s(), self.core.pace_s()
        if eta is not None and pace is not None:
            return measured, total, eta + pace * later
        return measured, total, None if self._pace_s is None else self._pace_s * (total - measured)

    def _pass_status(self, stops: SequencerStatus) -> VerifierStatus:
        measured, total, eta = self._progress()
        return VerifierStatus(self.phase, stops.level, "", replace(stops, eta_s=None), measured, total, eta)

    def _status(self, level: Level, detail: str) -> VerifierStatus:
        measured, total, eta = self._progress()
        return VerifierStatus(self.phase, level, detail, None, measured, total, eta)
