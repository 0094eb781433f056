"""A campaign's graph while it runs: its nodes started, watched by a monitor node in this process,
restarted where they can pick up, and stopped with the bag complete."""

from __future__ import annotations

import os
import shutil
import signal
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.bag.metadata import read_metadata
from scara_cpa_ros.bag.recover import bag_files, recover_bag
from scara_cpa_ros.cli.bars import CampaignBar, counted
from scara_cpa_ros.cli.campaign_options import CampaignOptions
from scara_cpa_ros.cli.interrupts import interrupted_by
from scara_cpa_ros.errors import BagError, NoCampaignYetError, NothingRecordedError, ScaraCpaError
from scara_cpa_ros.graph import Graph, graph_environment
from scara_cpa_ros.graph.restarts import Restarts, stopped
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.nodes.service_call import call_asking_again
from scara_cpa_ros.sequencing.status import State
from scara_cpa_ros.topics import (
    COMPENSATOR_TRAJECTORY,
    DEFAULT_CONTROLLER,
    JOINT_STATES,
    PLAN,
    SEQUENCER_START,
    SEQUENCER_SWEEP,
    TRACKER_POINT,
    TRACKER_STREAM,
    joint_trajectory_topic,
    sweep_pose_topic,
    verification_pose_topic,
)
from scara_cpa_ros.verification import PASSES, VerificationDocument


def _tied_in(bag: Path) -> int:
    """The tied points the bag being recorded holds on disk so far (0: none yet, or no plan recorded yet)."""
    try:
        return len(read_campaign(bag, in_progress=True).tied)
    except (BagError, NoCampaignYetError):
        return 0


@contextmanager
def setting_up() -> Iterator[None]:
    """A campaign's set-up, before its first node starts (its files read, its robot drawn, on a loaded machine
    seconds): an interrupt meanwhile is said, no node started and no bag recorded, and passed on."""
    try:
        yield
    except BaseException as error:
        if not interrupted_by(error):
            raise
        print("interrupted before any node started; no bag was recorded", file=sys.stderr, flush=True)
        raise KeyboardInterrupt from None


class CampaignSession:
    """One isolated graph with the campaign's nodes, and a monitor node in this process."""

    def __init__(self, options: CampaignOptions) -> None:
        self.options = options
        files = options.files
        self.graph = Graph(options.domain, files.logs)
        self.restarts = Restarts(files.logs, files.calibration)
        self.monitor: Any = None
        self.executor: Any = None

    def start(self, nodes: list[tuple[str, Any]]) -> None:
        self.options.files.logs.mkdir(parents=True, exist_ok=True)
        for node, parameters in nodes:
            self.graph.start(node, parameters)
        # The monitor lives in this process: same isolated domain, localhost discovery.
        os.environ.update(graph_environment(self.options.domain))
        from rclpy.executors import SingleThreadedExecutor

        from scara_cpa_ros.nodes.base import init_ros
        from scara_cpa_ros.nodes.monitor import CampaignMonitor

        init_ros()  # Ctrl-C, SIGTERM: the command's KeyboardInterrupt, which stops the graph
        self.monitor = CampaignMonitor()
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.monitor)

    @contextmanager
    def running(self, nodes: list[tuple[str, Any]]) -> Iterator[CampaignSession]:
        """The graph of `nodes`, its sequencer started once everything it publishes is listened to; after the
        work, the recorder's topics taken up; at the end (Ctrl-C too) every node stopped, the bag complete."""
        try:
            self.start(nodes)
            self.wait_for_recording()
            yield self
            self.finish_recording()
        except BaseException as error:
            if not interrupted_by(error):
                raise
            print("interrupted: stopping every node", file=sys.stderr, flush=True)
            self.close()
            print(f"every node stopped; {self.bag_left()}", file=sys.stderr)
            raise KeyboardInterrupt from None
        finally:
            self.close()

    def spin(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
            for dead in self.graph.dead():
                code = dead.process.returncode
                self.graph.restart(dead, self.restarts.after(dead.name, code))
                print(f"{stopped(dead.name, code)}: started it again", flush=True)
            if self.monitor.refused:
                raise ScaraCpaError(f"the campaign's graph sent what it documents not: {self.monitor.refused}")

    def _needed(self) -> dict[str, int]:
        """The topics the campaign's data is on, and how many nodes listen to each: the recorder and the
        identification node where there is one (a drift check has none; and, for the pose test, the
        compensator and the verifier)."""
        recording = 1 + any(node.name == "identification" for node in self.graph.nodes)
        needed = {joint_trajectory_topic(DEFAULT_CONTROLLER): 2, TRACKER_POINT: recording + 1}
        needed |= {sweep_pose_topic(int(k)): recording for k in set(self.options.plan.sweep)}
        continuous = bool(self.options.plan.continuous)
        if continuous:
            # The sweeps' streams, from their first reading: the recorder, the identification and the sequencer
            # (which watches the stream: with it alone beside the recorder, a sweep could stream unheard).
            needed |= {SEQUENCER_SWEEP: 2, TRACKER_STREAM: 3, JOINT_STATES: 3}
        if self.options.pose_test is not None:
            needed |= {verification_pose_topic(name): 1 for name in PASSES}
            needed |= {COMPENSATOR_TRAJECTORY: 2, TRACKER_STREAM: 2 + 2 * continuous}
        return needed

    def _wait_for_listeners(self, timeout_s: float) -> None:
        """Until every topic of _needed has its listeners."""
        deadline = time.monotonic() + timeout_s
        while not all(self.monitor.count_subscribers(t) >= n for t, n in self._needed().items()):
            if time.monotonic() > deadline:
                raise ScaraCpaError(
                    f"the graph did not come up within {timeout_s:g} s: see the logs in {self.options.files.logs}"
                )
            self.spin(0.1)

    def _wait_for_joint_states(self, timeout_s: float) -> None:
        """Until the identification node says it takes /joint_states: a subscription the graph lists may not
        be matched by the publisher yet (discovery on a loaded machine), and a sweep's joint states lost to it
        would lose the sweep."""
        deadline = time.monotonic() + timeout_s
        while (status := self.monitor.identification.last) is None or not status.counts.joint_states_received:
            if time.monotonic() > deadline:
                raise ScaraCpaError(f"the identification node took no /joint_states within {timeout_s:g} s: see the "
                                    f"logs in {self.options.files.logs}")  # fmt: skip
            self.spin(0.1)

    def _wait_for_tracker(self, timeout_s: float) -> None:
        """Until leica_tracker says it is ready: connected to emscon_sim, the tracker set up (a measurement
        asked before then fails, and the sequencer's retries could be spent on it)."""
        deadline = time.monotonic() + timeout_s
        while not self.monitor.tracker_ready:
            if time.monotonic() > deadline:
                raise ScaraCpaError(f"the leica_tracker driver was not ready within {timeout_s:g} s: see "
                                    f"{self.options.files.logs / 'leica_tracker.log'}")  # fmt: skip
            self.spin(0.1)

    def wait_for_recording(self, timeout_s: float = 30.0) -> None:
        """Starts the sequencer once everything it publishes is listened to."""
        from std_srvs.srv import Trigger

        self._wait_for_listeners(timeout_s)
        if self.options.plan.continuous:
            self._wait_for_joint_states(timeout_s)
        if self.options.tracker == "emscon":
            self._wait_for_tracker(timeout_s)
        client = self.monitor.create_client(Trigger, SEQUENCER_START)
        deadline = time.monotonic() + timeout_s
        while not client.wait_for_service(timeout_sec=0.1) and time.monotonic() < deadline:
            self.spin(0.1)
        # Asked again where its response was lost: a started sequencer answers a start alike.
        if call_asking_again(client, Trigger.Request(), self.spin, max(0.0, deadline - time.monotonic())) is None:
            raise ScaraCpaError(f"the sequencer did not answer its start within {timeout_s:g} s: see "
                                f"{self.options.files.logs / 'sequencer.log'}")  # fmt: skip

    def finish_recording(self, timeout_s: float = 30.0) -> None:
        """Before the graph stops: the recorder running now (one started again late in the campaign too)
        records every topic the campaign's data is on, so it has their latched history; the latched
        results are recorded too."""
        recorder = next(node for node in self.graph.nodes if node.name == "recorder")
        needed = set(self._needed())
        deadline = time.monotonic() + timeout_s
        while (
            (status := self.monitor.recorder.last) is None or status.pid != recorder.pid or needed - set(status.topics)
        ):
            if time.monotonic() > deadline:
                raise ScaraCpaError(f"the recorder did not take up every topic within {timeout_s:g} s: see "
                                    f"{self.options.files.logs / 'recorder.log'}")  # fmt: skip
            self.spin(0.1)
        self.spin(0.5)
        # Taken up is not received: a recorder started again late gets the ties' history once it has discovered
        # their publishers (seconds on a loaded machine). The graph stops once the bag on disk holds every tie.
        stops, bag = len(self.options.plan), self.options.files.bag
        while (held := _tied_in(bag)) < stops:
            if time.monotonic() > deadline:
                raise ScaraCpaError(f"the recorder had {held} of the {stops} tied points in {bag} after "
                                    f"{timeout_s:g} s: see {self.options.files.logs / 'recorder.log'}")  # fmt: skip
            self.spin(0.5)

    def _check_deadline(self, deadline: float, what: str) -> None:
        if time.monotonic() > deadline:
            raise ScaraCpaError(
                f"no {what} within {self.options.timeout_s:g} s: see the logs in {self.options.files.logs}"
            )

    def _run_until(self, deadline: float, what: str, received: Callable[[], Any], bar: CampaignBar,
                   shown: Any, failing: dict[str, Any]) -> Any:  # fmt: skip
        """Until `received()` gives the document: the progress of the node `shown` on its `bar`, the run
        given up on an ERROR of one of the nodes `failing` (what its failure is called: its status watch) or at
        the deadline."""
        try:
            while (document := received()) is None:
                self._check_deadline(deadline, what)
                for failure, watch in failing.items():
                    if watch.error:
                        raise ScaraCpaError(f"{failure}: {watch.error}")
                bar.show(shown)
                self.spin(0.1)
        finally:
            bar.close()
        return document

    def run_until_calibrated(self, deadline: float) -> CalibrationDocument:
        """The calibration, once the identification node has published it; the sequencer's progress shown."""
        monitor = self.monitor
        plan = self.options.plan
        bar = CampaignBar(len(plan), unit=counted(len(plan), len(plan.continuous)))
        document: CalibrationDocument = self._run_until(deadline, "calibration", lambda: monitor.calibration, bar,
                                                        monitor.sequencer,
                                                        {"identification failed": monitor.identification,
                                                         "the campaign stopped": monitor.sequencer})  # fmt: skip
        return document

    def run_until_measured(self, deadline: float) -> None:
        """Until the sequencer has measured every stop of the plan (a drift check's)."""
        monitor = self.monitor

        def done() -> bool | None:
            status = monitor.sequencer.last
            return True if status is not None and status.state == State.DONE else None

        self._run_until(deadline, "measurement", done, CampaignBar(len(self.options.plan)), monitor.sequencer,
                        {"the sequencer failed": monitor.sequencer})  # fmt: skip

    def run_until_verified(self, deadline: float) -> VerificationDocument:
        """The pose test's document, once the verifier has measured both passes."""
        assert self.options.pose_test is not None
        monitor = self.monitor
        bar = CampaignBar(len(PASSES) * len(self.options.pose_test), node="verifier")
        document: VerificationDocument = self._run_until(deadline, "verification", lambda: monitor.verification,
                                                         bar, monitor.verifier,
                                                         {"verification failed": monitor.verifier})  # fmt: skip
        return document

    def bag_left(self) -> str:
        """What the campaign leaves, once closed: its bag (complete), or none."""
        bag = self.options.files.bag
        return f"the bag {bag} is complete" if (bag / "metadata.yaml").exists() else "no bag was recorded"

    def close(self) -> None:
        """Every node stopped (a second Ctrl-C or SIGTERM meanwhile waits: no node is left running), the bag
        completed from what is on disk if the recorder could not finish it, or removed if it holds no plan (the
        campaign stopped before its sequencer published one: nothing in it belongs to a campaign)."""
        handlers = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            self._close()
        finally:
            for sig, handler in handlers.items():
                signal.signal(sig, handler)

    def _close(self) -> None:
        if self.monitor is not None:
            import rclpy

            self.executor.shutdown()
            self.monitor.destroy_node()
            rclpy.try_shutdown()
            self.monitor = None
        for line in self.graph.stop():
            print(f"warning: {line}", file=sys.stderr)
        bag = self.options.files.bag
        if bag.exists() and not (bag / "metadata.yaml").exists():
            # The recorder was ended before it finished its bag: complete it from what is on disk.
            try:
                recovery = recover_bag(bag)
            except NothingRecordedError as error:
                if len(bag_files(bag)) > 1:
                    raise  # the file of a split bag: the others may hold data, which is never removed
                shutil.rmtree(bag)  # not one message in it: there is no bag, and none is claimed
                print(f"the recorder had recorded nothing when it stopped ({error}): no bag", file=sys.stderr)
                return
            print(f"the recorder did not finish {bag} in time: recovered it ({recovery.messages} messages)",
                  file=sys.stderr)  # fmt: skip
        if bag.exists() and len(bag_files(bag)) == 1 and not _holds_the_plan(read_metadata(bag)):
            # Stopped before the sequencer published its plan (its nodes still starting): the joint states or
            # readings recorded meanwhile belong to no campaign, so no bag is claimed.
            shutil.rmtree(bag)


def _holds_the_plan(info: dict[str, Any]) -> bool:
    """Whether a bag's metadata (rosbag2_bagfile_information) counts a message of the campaign's plan."""
    return any(
        t["topic_metadata"]["name"] == PLAN and t["message_count"] for t in info.get("topics_with_message_count", [])
    )
