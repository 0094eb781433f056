"""sequencer: the stopped-robot campaign: command a pose, wait until stopped, measure, tie, next."""

from __future__ import annotations

import os
import re
import time
import uuid
from pathlib import Path

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.plan_file import read_plan
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.model.vector_model import REVOLUTE
from scara_cpa_ros.nodes.common import ERROR, LATCHED, OK, RELIABLE, TIED, WARN, diagnostic, run, stamp_ns, to_stamp
from scara_cpa_ros.sequencing import Progress, StandstillDetector
from scara_cpa_ros.topics import (
    JOINT_COMMAND,
    JOINT_STATES,
    PLAN,
    SEQUENCER_ABORT,
    SEQUENCER_PAUSE,
    SEQUENCER_START,
    SEQUENCER_STATUS,
    TRACKER_MEASURE,
    TRACKER_POINT,
    sweep_pose_topic,
)

_STAMP = re.compile(r"stamp_ns=(\d+)")
_RESEND_NS = 500_000_000
_TRACKER_PROBE_NS = 2_000_000_000


class Sequencer(Node):
    """States: waiting (for start), moving, measuring, reading, paused, done, aborted."""

    def __init__(self) -> None:
        super().__init__("sequencer")
        defaults = {
            "plan_file": "",
            "speed_threshold": 2e-3,
            "speed_threshold_linear": 1e-3,
            "position_tolerance": 1e-4,
            "position_tolerance_linear": 1e-4,
            "dwell_s": 0.1,
            "settle_timeout_s": 5.0,
            "measure_retries": 5,
            "measure_timeout_s": 2.0,
            "autostart": True,
            "progress_file": "",
            "campaign_id": "",
        }
        p = {name: self.declare_parameter(name, value).value for name, value in defaults.items()}
        plan_path = Path(p["plan_file"]) if p["plan_file"] else config_file("paper_plan.yaml")
        self.plan, self.joint_names = read_plan(plan_path)
        self.progress_file = Path(p["progress_file"]) if p["progress_file"] else None
        self.plan_file_text = plan_path.read_text(encoding="utf-8")
        saved = self._load_progress()
        # The published plan carries the campaign's identity, so that no one mixes two campaigns' points.
        campaign_id = saved.get("campaign_id") or p["campaign_id"] or uuid.uuid4().hex
        self.plan_text = f"# campaign_id: {campaign_id}\n{self.plan_file_text}"
        revolute = np.array([t == REVOLUTE for t in self.plan.joint_types])
        self.detector = StandstillDetector(
            np.where(revolute, p["speed_threshold"], p["speed_threshold_linear"]),
            np.where(revolute, p["position_tolerance"], p["position_tolerance_linear"]),
            int(float(p["dwell_s"]) * 1e9),
        )
        self.settle_timeout_ns = int(float(p["settle_timeout_s"]) * 1e9)
        self.measure_timeout_ns = int(float(p["measure_timeout_s"]) * 1e9)
        self.max_retries = int(p["measure_retries"])
        self.state = "waiting"
        self.stop = 0
        self.tries = 0
        self.lost = 0
        self.progress = Progress(len(self.plan))
        self.command_ns = 0
        self.sent_ns = 0
        self.request_ns = 0
        self.pending = None
        self.expected_stamp: int | None = None
        self.recent_readings: dict[int, PointStamped] = {}
        self.still_after_reading = False
        self.waiting_for_tracker = False
        self.paused_ns = 0
        self.velocity = np.zeros(len(self.joint_names))
        self.message = "waiting for start"

        self.command_pub = self.create_publisher(JointState, JOINT_COMMAND, RELIABLE)
        self.plan_pub = self.create_publisher(String, PLAN, LATCHED)
        self.status_pub = self.create_publisher(DiagnosticArray, SEQUENCER_STATUS, LATCHED)
        joints = sorted(set(int(s) for s in self.plan.sweep))
        self.pose_pubs = {k: self.create_publisher(JointState, sweep_pose_topic(k), TIED) for k in joints}
        self.create_subscription(JointState, JOINT_STATES, self._on_joint_state, RELIABLE)
        self.create_subscription(PointStamped, TRACKER_POINT, self._on_reading, RELIABLE)
        self.tracker = self.create_client(Trigger, TRACKER_MEASURE)
        self.create_service(Trigger, SEQUENCER_START, self._on_start)
        self.create_service(SetBool, SEQUENCER_PAUSE, self._on_pause)
        self.create_service(Trigger, SEQUENCER_ABORT, self._on_abort)
        self.plan_pub.publish(String(data=self.plan_text))
        self.done: list[dict] = list(saved.get("done", []))
        self.stop = len(self.done)
        if self.done:
            # The last tie may not have left before the restart: publish it again (a repeat is harmless).
            last = self.done[-1]
            pose = JointState(name=list(self.joint_names), position=list(last["q"]))
            pose.header.stamp = to_stamp(int(last["stamp_ns"]))
            self.pose_pubs[int(last["sweep"])].publish(pose)
            self.progress.done = self.stop
            self.get_logger().info(f"resuming at stop {self.stop + 1} of {len(self.plan)} ({self.progress_file})")
        self.autostart = bool(p["autostart"])
        self.create_timer(0.02, self._tick)
        self.create_timer(0.5, self._publish_status)
        self.get_logger().info(f"plan {plan_path}: {len(self.plan)} stops")

    # --- progress that survives a restart -------------------------------------------------
    def _load_progress(self) -> dict:
        if self.progress_file is None or not self.progress_file.exists():
            return {}
        try:
            document = yaml.safe_load(self.progress_file.read_text(encoding="utf-8"))
            same_plan = document["plan"] == self.plan_file_text and isinstance(document["done"], list)
        except (OSError, yaml.YAMLError, TypeError, KeyError):
            raise ScaraCpaError(
                f"{self.progress_file}: not a sequencer progress file: remove it to start over"
            ) from None
        if not same_plan:
            raise ScaraCpaError(f"{self.progress_file} is the progress of another plan: remove it to start over")
        return document

    def _save_progress(self) -> None:
        if self.progress_file is None:
            return
        temporary = self.progress_file.with_name(self.progress_file.name + ".tmp")
        campaign_id = self.plan_text.split("\n", 1)[0].removeprefix("# campaign_id: ")
        document = {"plan": self.plan_file_text, "campaign_id": campaign_id, "done": self.done}
        temporary.write_text(yaml.safe_dump(document), encoding="utf-8")
        os.replace(temporary, self.progress_file)

    # --- services --------------------------------------------------------------------------
    def _on_start(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        if self.state in ("done", "aborted"):
            response.success, response.message = False, f"the campaign is {self.state}: start a new sequencer"
        else:
            self.autostart = True
            if self.state == "paused":
                self._resume()
            response.success, response.message = True, "started"
        return response

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        if request.data and self.state not in ("done", "aborted"):
            self._set("paused", "paused by request")
        elif not request.data and self.state == "paused":
            self._resume()
        response.success, response.message = True, self.state
        return response

    def _on_abort(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self._set("aborted", f"aborted by request at stop {self.stop + 1} of {len(self.plan)}", ERROR)
        response.success, response.message = True, "aborted"
        return response

    # --- the campaign ----------------------------------------------------------------------
    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _set(self, state: str, message: str, level: bytes = OK) -> None:
        self.state, self.message = state, message
        log = self.get_logger().error if level == ERROR else self.get_logger().info
        log(message)
        self._publish_status(level)

    def _resume(self) -> None:
        self.state = "waiting"
        self.waiting_for_tracker = False
        self.message = "resuming"

    def _ready(self) -> bool:
        return self.command_pub.get_subscription_count() > 0 and self.tracker.service_is_ready()

    def _command(self) -> None:
        self.command_ns = self._now_ns()
        self.detector.reset(self.plan.q[self.stop], self.command_ns)
        self._send_command()
        self.tries = 0
        self.state = "moving"
        self.message = f"stop {self.stop + 1} of {len(self.plan)} (sweep {self.plan.sweep[self.stop]}): moving"

    def _send_command(self) -> None:
        self.sent_ns = self._now_ns()
        command = JointState(name=list(self.joint_names), position=self.plan.q[self.stop].tolist())
        command.header.stamp = to_stamp(self.sent_ns)
        self.command_pub.publish(command)

    def _request_measure(self) -> None:
        self.tries += 1
        self.request_ns = self._now_ns()
        self.pending = self.tracker.call_async(Trigger.Request())
        self.expected_stamp = None
        self.still_after_reading = False
        self.state = "measuring"

    def _retry(self, why: str) -> None:
        self.lost += 1
        if self.tries > self.max_retries:
            # Paused until the tracker answers again: it is asked every few seconds.
            self.waiting_for_tracker = True
            self.paused_ns = self._now_ns()
            self._set("paused", f"stop {self.stop + 1}: {why} ({self.tries} tries): paused until the tracker "
                      "answers again", WARN)  # fmt: skip
            return
        self.get_logger().warning(f"stop {self.stop + 1}: {why}; measuring again")
        self.state = "moving" if not self.detector.stopped else "measuring"
        if self.state == "measuring":
            self._request_measure()

    def _tick(self) -> None:
        now = self._now_ns()
        if self.state == "paused" and self.waiting_for_tracker and now - self.paused_ns > _TRACKER_PROBE_NS:
            self.paused_ns = now
            if self.tracker.service_is_ready() and self.detector.stopped:
                self.get_logger().info(f"stop {self.stop + 1}: asking the tracker again")
                self._request_measure()
        elif self.state == "waiting":
            if self.autostart and self._ready():
                self.progress.begin(time.monotonic())
                if self.stop >= len(self.plan):
                    self._set("done", f"campaign complete: {len(self.plan)} stops measured")
                else:
                    self._command()
        elif self.state == "moving":
            if now - self.sent_ns > _RESEND_NS:
                # A command sent while discovery was still under way can be dropped: send it again
                # (the robot ignores a repeat of the goal it already has).
                self._send_command()
            if now - self.command_ns > self.settle_timeout_ns:
                self._set(
                    "paused",
                    f"stop {self.stop + 1}: the robot did not settle within "
                    f"{self.settle_timeout_ns / 1e9:g} s; nothing measured; resume to try again",
                    ERROR,
                )
        elif self.state == "measuring" and self.pending is not None:
            if self.pending.done():
                result = self.pending.result()
                self.pending = None
                match = _STAMP.search(result.message) if result and result.success else None
                if match is None:
                    self._retry(result.message if result else "the tracker gave no answer")
                else:
                    self.expected_stamp = int(match.group(1))
                    self.state = "reading"
                    self._tie()
            elif now - self.request_ns > self.measure_timeout_ns:
                self.pending = None
                self._retry(f"the tracker did not answer within {self.measure_timeout_ns / 1e9:g} s")
        elif self.state == "reading" and now - self.request_ns > self.measure_timeout_ns:
            self._retry("the tracker's reading did not arrive")

    def _on_joint_state(self, state: JointState) -> None:
        if list(state.name) != list(self.joint_names):
            return
        self.velocity = np.array(state.velocity, float)
        stamp = stamp_ns(state.header.stamp)
        stopped = self.detector.update(stamp, state.position, state.velocity)
        if self.state == "moving" and stopped:
            self._request_measure()
        elif self.state in ("measuring", "reading") and not stopped:
            # Moving again while the tracker measures: the reading, if any, is not taken.
            self.pending = None
            self.state = "moving"
            self.get_logger().warning(f"stop {self.stop + 1}: the robot moved during the measurement; waiting again")
        elif self.state == "reading" and self.expected_stamp is not None and stamp > self.expected_stamp:
            # Still on both sides of the reading: only now is it known that the robot stood still.
            self.still_after_reading = True
            self._tie()

    def _on_reading(self, reading: PointStamped) -> None:
        # The reading may arrive before the service's answer: keep the last few.
        self.recent_readings[stamp_ns(reading.header.stamp)] = reading
        while len(self.recent_readings) > 20:
            self.recent_readings.pop(next(iter(self.recent_readings)))
        self._tie()

    def _tie(self) -> None:
        """Publishes the pose of the stop, stamped as its reading, once both are in hand."""
        reading = self.recent_readings.get(self.expected_stamp) if self.state == "reading" else None
        if reading is None or not self.still_after_reading:
            return
        pose = JointState(
            name=list(self.joint_names), position=self.plan.q[self.stop].tolist(), velocity=self.velocity.tolist()
        )
        pose.header.stamp = reading.header.stamp
        sweep = int(self.plan.sweep[self.stop])
        # Saved before it is published: a restart then re-sends it rather than measures the stop again.
        self.done.append({"stop": self.stop + 1, "sweep": sweep, "stamp_ns": stamp_ns(reading.header.stamp),
                          "q": self.plan.q[self.stop].tolist()})  # fmt: skip
        self._save_progress()
        self.pose_pubs[sweep].publish(pose)
        self.progress.done += 1
        eta = self.progress.eta_s(time.monotonic())
        self.get_logger().info(
            f"stop {self.stop + 1} of {len(self.plan)} (sweep {self.plan.sweep[self.stop]}) measured"
            + (f", ETA {eta:.0f} s" if eta is not None else "")
        )
        if self.waiting_for_tracker:
            self.waiting_for_tracker = False
            self.message = "the tracker answers again: resumed"
            self.get_logger().info(self.message)
        self.stop += 1
        self.state = "waiting"
        self.expected_stamp = None
        self._publish_status()

    def _publish_status(self, level: bytes | None = None) -> None:
        if level is None:
            level = WARN if self.state == "paused" else (ERROR if self.state == "aborted" else OK)
        eta = self.progress.eta_s(time.monotonic())
        values = {
            "state": self.state,
            "stop": self.stop,
            "stops": len(self.plan),
            "lost_readings": self.lost,
            "eta_s": f"{eta:.1f}" if eta is not None else "",
        }
        self.status_pub.publish(diagnostic(self, "sequencer", level, self.message, values))


def main(args: list[str] | None = None) -> int:
    return run(Sequencer, "sequencer", args)


if __name__ == "__main__":
    raise SystemExit(main())
