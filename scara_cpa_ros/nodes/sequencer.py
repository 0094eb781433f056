"""sequencer: the campaign on the graph, stops then continuous sweeps; its logic is sequencing.Sequencer."""

from __future__ import annotations

import uuid
from functools import partial
from pathlib import Path
from typing import Any, assert_never

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState, PointCloud2
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import JointTrajectory

from scara_cpa_ros import sequencing, topics
from scara_cpa_ros.config import config_file
from scara_cpa_ros.errors import StreamError
from scara_cpa_ros.files import read_text
from scara_cpa_ros.graph.parameters import SequencerParameters
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.diagnostics import diagnostic
from scara_cpa_ros.nodes.messages import joint_trajectory, to_stamp
from scara_cpa_ros.nodes.qos import LATCHED, RELIABLE, STREAMED, TIED
from scara_cpa_ros.nodes.stop_driver import TICK_S, StopDriver
from scara_cpa_ros.sequencing import (
    CommandPose,
    CommandSweep,
    RequestMeasurement,
    SequencerStatus,
    State,
    SweepEvent,
    SwitchContinuous,
    TiePose,
)
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.status import Answer, Log


class SequencerNode(ScaraCpaNode):
    """Translates joint states, tracker replies, readings and service calls into the Sequencer's
    events, and its actions into commands, measure requests, tied poses and statuses."""

    NODE_NAME = "sequencer"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare(SequencerParameters())
        plan_path = Path(p.plan_file) if p.plan_file else config_file("paper_plan.yaml")
        robot_path = Path(p.robot) if p.robot else None
        plan, _, robot, _ = sequencing.read_plan_for_robot(plan_path, robot_path)
        plan_text = read_text(plan_path)
        progress = sequencing.ProgressFile(Path(p.progress_file), plan_text) if p.progress_file else None
        saved = progress.load() if progress else None
        # The published plan carries the campaign's identity, so that no one mixes two campaigns' points.
        campaign_id = saved.campaign_id if saved else (p.campaign_id or uuid.uuid4().hex)
        self.set_parameters([Parameter("campaign_id", value=campaign_id)])
        save = partial(progress.save, campaign_id) if progress else None
        self.core = sequencing.Sequencer(plan, p.detector(plan.joint_types), p.timing(), saved.done if saved else (),
                                         save, robot, campaign_id, saved.swept if saved else ())  # fmt: skip
        self.driver = StopDriver(self, robot, self.core, self._handle)
        self.command_pub = self.create_publisher(JointTrajectory, topics.joint_trajectory_topic(p.controller), RELIABLE)
        plan_pub = self.create_publisher(String, topics.PLAN, LATCHED)
        self.status_pub = self.create_publisher(DiagnosticArray, topics.SEQUENCER_STATUS, LATCHED)
        sweeps = sorted(set(int(s) for s in plan.sweep))
        self.pose_pubs = {k: self.create_publisher(JointState, topics.sweep_pose_topic(k), TIED) for k in sweeps}
        self.create_subscription(PointStamped, topics.TRACKER_POINT, self._on_reading, RELIABLE)
        if plan.continuous:
            # Watched to know each sweep's stream whole: a run with a gap or cut short is swept again.
            self.create_subscription(PointCloud2, topics.TRACKER_STREAM, self._on_stream, STREAMED)
        # Offered only for continuous sweeps, as the pose topics are for the plan's stopped sweeps.
        self.sweep_pub = self.create_publisher(String, topics.SEQUENCER_SWEEP, TIED) if plan.continuous else None
        self.create_service(Trigger, topics.SEQUENCER_START, self._on_start)
        self.create_service(SetBool, topics.SEQUENCER_PAUSE, self._on_pause)
        self.create_service(Trigger, topics.SEQUENCER_ABORT, self._on_abort)
        plan_pub.publish(String(data=sequencing.with_campaign_id(plan_text, campaign_id)))
        self.get_logger().info(f"plan {plan_path}: {len(plan)} stops")
        self.driver.perform(self.core.startup(self.driver.now()))
        if p.autostart:
            self.driver.perform(self.core.start(self.driver.now()))
        self.create_timer(TICK_S, self._tick)

    def _handle(self, actions: list[sequencing.Action]) -> Answer | None:
        answer = None
        for action in actions:
            match action:
                case CommandPose(q=q):
                    self.command_pub.publish(self.driver.trajectory_to(q))
                case CommandSweep(points=points, start_ns=start_ns):
                    trajectory = joint_trajectory(self.driver.robot.joint_names, points)
                    trajectory.header.stamp = to_stamp(start_ns)
                    self.command_pub.publish(trajectory)
                case SweepEvent():
                    assert self.sweep_pub is not None  # the core sweeps a plan's continuous sweeps only
                    self.sweep_pub.publish(String(data=action.encode()))
                case TiePose(tied=tied):
                    # velocity: each joint's direction of approach, its lost motion's side; effort: its travel
                    # since its last reversal (msg_docs/topics.md)
                    pose = JointState(name=list(self.driver.robot.joint_names), position=list(tied.q),
                                      velocity=list(tied.approach), effort=list(tied.travel))  # fmt: skip
                    pose.header.stamp = to_stamp(tied.stamp_ns)
                    self.pose_pubs[tied.sweep].publish(pose)
                case SequencerStatus():
                    self.status_pub.publish(diagnostic(self, "sequencer", action.report()))
                    if action.state in (State.DONE, State.ABORTED):
                        self.driver.end_joint_states()
                case Answer():
                    answer = action
                case RequestMeasurement() | SwitchContinuous() | Log():
                    raise AssertionError(f"{action} is the stop driver's to perform")
                case _:
                    assert_never(action)
        return answer

    def _tick(self) -> None:
        streams = not self.core.plan.continuous or self.driver.continuous.service_is_ready()
        self.driver.tick(self.command_pub.get_subscription_count() > 0, streams)

    def _on_stream(self, batch: PointCloud2) -> None:
        try:
            stamps, _ = topics.stream_points(stamp_ns(batch.header.stamp), bytes(batch.data))
        except StreamError as error:
            self.get_logger().warning(f"a {topics.TRACKER_STREAM} batch set aside: {error}")
            return
        self.driver.perform(self.core.stream_batch(self.driver.now(), stamps))

    def _on_reading(self, reading: PointStamped) -> None:
        self.driver.perform(self.core.reading(self.driver.now(), stamp_ns(reading.header.stamp)))

    def _answer(self, actions: list[sequencing.Action], response: Any) -> Any:
        answer = self.driver.perform(actions)
        assert answer is not None
        response.success, response.message = answer.success, answer.message
        return response

    def _on_start(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        return self._answer(self.core.start(self.driver.now()), response)

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        return self._answer((self.core.pause if request.data else self.core.resume)(self.driver.now()), response)

    def _on_abort(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        return self._answer(self.core.abort(self.driver.now()), response)


def main(args: list[str] | None = None) -> int:
    return run(SequencerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
