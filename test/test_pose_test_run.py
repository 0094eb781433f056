"""The verifier's decisions without ROS: two passes in order, the nominal joints commanded in both, the
approaches recorded in the first cycles (a stream that breaks switched off and on again), the whole test's
progress, an unverifiable calibration refused."""

from __future__ import annotations

import numpy as np
import pytest

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import CommandPose, RequestMeasurement, StoppedRobotRule, SwitchContinuous
from scara_cpa_ros.status import Level, Log
from scara_cpa_ros.verification import (
    Finished,
    PoseTestRun,
    PublishStop,
    RunSettings,
    VerificationDocument,
    VerifierStatus,
)
from scara_cpa_ros.verification.evaluation import attained_in_base

STEP_NS = 10_000_000
ROBOT = read_robot(shipped_robot_file(("revolute", "revolute")))
NOMINAL = ROBOT.nominal_model()
CALIBRATION = NOMINAL.with_parameters(a1=NOMINAL.parameters["a1"] + 5e-4, dtheta2=1e-3)
RULE = StoppedRobotRule(dwell_s=0.02)


class FakeCell:
    """The robot reaches the run's goal for the stop at the next step (the compensator's correction in
    the second pass); the tracker reads where the calibrated robot's target is, and its stream breaks at
    break_ns (if given) until its mode is switched off and on again."""

    def __init__(self, run: PoseTestRun, break_ns: int | None = None) -> None:
        self.run = run
        self.break_ns = break_ns
        self.broken = False
        self.switches: list[SwitchContinuous] = []
        self.now = 0
        self.actions: list = []
        self.commanded: list[tuple[str, tuple[float, ...]]] = []
        self.streaming = False
        self.q: np.ndarray | None = None
        self.requests: list[int] = []

    def take(self, actions: list) -> None:
        for action in actions:
            if isinstance(action, CommandPose):
                self.commanded.append((self.run.pass_name, action.q))
                self.q = self.run.core.plan.q[self.run.core.stop]
            elif isinstance(action, RequestMeasurement):
                self.requests.append(action.request)
            elif isinstance(action, SwitchContinuous):
                self.switches.append(action)
        self.actions += actions

    def step(self) -> None:
        self.now += STEP_NS
        run, now = self.run, self.now
        switches, self.switches = self.switches, []
        for switch in switches:
            self.broken = self.broken and not (self.streaming and not switch.on)
            self.streaming = switch.on
            mode = f"continuous mode {'on' if switch.on else 'off'}"
            self.take(run.continuous_reply(now, switch.request, True, mode))
        if self.break_ns is not None and now >= self.break_ns and self.streaming:
            self.broken, self.break_ns = True, None
        if self.q is not None:
            self.take(run.joint_state(now, now, self.q, np.zeros(2)))
            if self.streaming and not self.broken:
                run.stream(now, np.array([now - STEP_NS // 2]), CALIBRATION.target_in_tracker(self.q[None]))
        requests, self.requests = self.requests, []
        for request in requests:
            self.take(run.reading(now, now, CALIBRATION.target_in_tracker(self.q[None])[0]))
            self.take(run.measure_reply(now, request, now, ""))
        self.take(run.tick(now, True, True))

    def of(self, kind: type) -> list:
        return [a for a in self.actions if isinstance(a, kind)]


def run_test(rule: StoppedRobotRule = RULE, break_ns: int | None = None) -> FakeCell:
    run = PoseTestRun(rule, RunSettings(cycles=4, time_scale=2.0))
    cell = FakeCell(run, break_ns)
    cell.take(run.waiting("/calibration/result"))
    cell.take(run.start(0, CALIBRATION, ROBOT))
    for _ in range(20_000):
        if cell.of(Finished):
            break
        cell.step()
    return cell


@pytest.fixture(scope="module")
def cell() -> FakeCell:
    return run_test()


def test_both_passes_measure_every_stop_in_order_and_command_the_nominal_joints(cell):
    stops = cell.of(PublishStop)
    per_pass = 1 + 5 * 4
    assert [s.pass_name for s in stops] == ["nominal"] * per_pass + ["compensated"] * per_pass
    test = cell.run.test
    for k, stop in enumerate(stops):
        np.testing.assert_array_equal(stop.q, test.positions.q[test.stop(k % per_pass)[1]])
    # What the compensator is sent is the nominal joints too: it corrects them itself.
    nominal = {tuple(q) for q in test.positions.q}
    assert {q for _, q in cell.commanded} <= nominal


def test_the_document_shows_the_calibration_s_effect_before_and_after(cell):
    [finished] = cell.of(Finished)
    document = finished.document
    assert document.robot == ROBOT.name and document.time_scale == 2.0 and document.cycles == 4
    for entry in document.positions:
        assert entry.before.ap_mm > 0.1 and entry.after.ap_mm < 1e-6  # the compensated joints land exactly
    assert VerificationDocument.decode(document.encode(), "test") == document


def test_the_approaches_of_the_first_three_cycles_are_recorded_then_the_stream_is_off(cell):
    switches = [a.on for a in cell.of(SwitchContinuous)]
    assert switches == [True, False, True, False, False]  # each pass's first three cycles, then the end
    [finished] = cell.of(Finished)
    streamed = [p.before.streamed_cycles for p in finished.document.positions]
    assert streamed == [3] * 5
    requests = [a.request for a in cell.of(SwitchContinuous)]
    assert requests == sorted(set(requests))  # each switch its own request, so that an old reply is told apart


def test_a_stream_that_breaks_is_switched_off_and_on_again_and_only_the_approaches_it_missed_are_lost(cell):
    """A beam break: the tracker's stream stops until its mode is switched off and on again (as a real
    tracker's, once the target is found again). The run does so once nothing comes for STREAM_QUIET_S; the
    approaches whose readings have the gap are left out, not measured from the readings after it."""
    slow = StoppedRobotRule(dwell_s=0.3)  # some stops a second, as a real robot's
    stops = run_test(slow).of(PublishStop)
    broken = run_test(slow, break_ns=stops[3].stamp_ns - 2 * STEP_NS)  # nominal pass, P3 of the first cycle
    warns = [a for a in broken.of(Log) if a.level == Level.WARN]
    assert len(warns) == 1 and "the tracker's stream stopped (no reading for 1.0 s)" in warns[0].text
    assert "switched off and on again; the approach under way is not recorded" in warns[0].text
    switches = [a.on for a in broken.of(SwitchContinuous)]
    assert switches == [True, False, True, False, True, False, False]
    [finished] = broken.of(Finished)
    before = [p.before.streamed_cycles for p in finished.document.positions]
    # P3 of the first cycle settled before the break; P4 and P5 got no reading, and the second cycle's P1
    # was under way when its stream came back: those three lost, the rest recorded.
    assert before == [2, 3, 3, 2, 2] and all(p.before.unsettled_cycles == 0 for p in finished.document.positions)
    assert [p.after.streamed_cycles for p in finished.document.positions] == [3] * 5
    clean = cell.of(Finished)[0].document
    for entry, reference in zip(finished.document.positions, clean.positions, strict=True):
        assert entry.before.ap_mm == reference.before.ap_mm and entry.after == reference.after


def test_a_continuous_mode_that_does_not_switch_is_a_warn_and_an_old_reply_nothing(cell):
    last = cell.of(SwitchContinuous)[-1]
    (warn,) = cell.run.continuous_reply(0, last.request, False, "no target in view")
    assert warn.level == Level.WARN and "did not switch off: no target in view" in warn.text
    assert cell.run.continuous_reply(0, last.request - 1, False, "late") == []
    assert cell.run.continuous_reply(0, last.request, True, "continuous mode off") == []


def test_the_progress_is_the_whole_test_s(cell):
    statuses = [s for s in cell.of(VerifierStatus) if s.stops is not None]
    total = 2 * (1 + 5 * 4)
    assert {s.total for s in statuses} == {total}
    measured = [s.measured for s in statuses]
    assert measured == sorted(measured) and measured[-1] == total
    # Once the pace is known, the ETA covers the pass to come too: it never falls to 0 between passes.
    first_pass = [s for s in statuses if s.phase == "nominal" and s.eta_s is not None]
    assert first_pass[-1].eta_s > 0.5 * min(s.eta_s for s in statuses if s.phase == "compensated" and s.eta_s)
    for status in cell.of(VerifierStatus):
        assert VerifierStatus.from_report(status.report()).report() == status.report()
    done = cell.of(VerifierStatus)[-1]
    assert (done.phase, done.level) == ("done", Level.OK)
    assert done.message == "done: verification published on /verification/result"


def test_an_attained_position_is_the_reading_in_the_calibration_s_base_frame():
    p = CALIBRATION.target_in_tracker(np.zeros((1, 2)))
    np.testing.assert_allclose(attained_in_base(CALIBRATION, NOMINAL, p), CALIBRATION.target_in_base(np.zeros((1, 2))),
                               atol=1e-12)  # fmt: skip


def test_a_calibration_whose_compensated_joints_leave_the_limits_is_refused():
    far = NOMINAL.with_parameters(a1=NOMINAL.parameters["a1"] * 0.5)
    run = PoseTestRun(RULE, RunSettings())
    with pytest.raises(ScaraCpaError, match="do not converge within the joint limits"):
        run.start(0, far, ROBOT)
    [status] = run.refused("no")
    assert status.level == Level.ERROR and status.message == "verification not run: no" and status.phase == "waiting"
