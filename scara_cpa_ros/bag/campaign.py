"""A recorded campaign read back from its bag: the plan and every tied point, ready to identify."""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from scara_cpa_ros.bag.qos import offered_qos
from scara_cpa_ros.bag.reader import BagReader
from scara_cpa_ros.bag.recover import bag_files, recorded_messages
from scara_cpa_ros.bag.types import decode, jazzy_typestore
from scara_cpa_ros.bag.writer import BagWriter
from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.data.tied_points import TiedPoints
from scara_cpa_ros.errors import BagError, NoCampaignYetError, PlanFileError, StreamError, SweepEventError
from scara_cpa_ros.files import load_yaml
from scara_cpa_ros.frames import TRACKER_FRAME
from scara_cpa_ros.identification.sweep_stream import SweepStream, campaign_points
from scara_cpa_ros.sequencing.continuous import SweepEvent
from scara_cpa_ros.sequencing.plan import Plan
from scara_cpa_ros.sequencing.plan_file import campaign_id_of, plan_document, plan_from_document, with_campaign_id
from scara_cpa_ros.stamps import stamp_ns, stamp_parts
from scara_cpa_ros.topics import (
    JOINT_STATES,
    PLAN,
    SEQUENCER_SWEEP,
    TRACKER_POINT,
    TRACKER_POINT_COVARIANCE,
    TRACKER_STREAM,
    stream_points,
    sweep_of_pose_topic,
    sweep_pose_topic,
)


@dataclass(frozen=True)
class RecordedCampaign:
    plan: Plan
    joint_names: tuple[str, ...]
    tied: TiedPoints
    plan_text: str
    """The plan as recorded: the campaign's identity."""
    stream: SweepStream | None = None
    """A plan's continuous sweeps: the stream, the joint states and the sweeps' events recorded."""
    stream_set_aside: tuple[str, ...] = ()

    @cached_property
    def _paired(self) -> tuple[PointSet | None, list[int], list[str]]:
        """The stream paired once (circle fits of thousands of readings), for the points and the rejections."""
        return campaign_points(self.tied, self.stream)

    @property
    def points(self) -> PointSet:
        """The stops' points, then the continuous sweeps' paired from the stream (BagError: none at all)."""
        points, _, problems = self._paired
        if points is None:
            raise BagError(f"no tied points in the campaign: {'; '.join(problems) or 'nothing recorded'}")
        return points

    @property
    def stamps(self) -> list[int]:
        """The reading's stamp of each point (row k is stamps[k - 1]): the stops', then the continuous sweeps'."""
        return self._paired[1]

    @property
    def set_aside(self) -> list[str]:
        """Why a reading, pose, batch or event was set aside, and why a continuous sweep was not paired."""
        return [*self.tied.set_aside, *self.stream_set_aside, *self._paired[2]]

    @property
    def campaign_id(self) -> str | None:
        return campaign_id_of(self.plan_text)


_CAMPAIGN_TYPES = {
    PLAN: "std_msgs/msg/String",
    TRACKER_POINT: "geometry_msgs/msg/PointStamped",
    TRACKER_POINT_COVARIANCE: "geometry_msgs/msg/PoseWithCovarianceStamped",
    "pose": "sensor_msgs/msg/JointState",
    SEQUENCER_SWEEP: "std_msgs/msg/String",
    TRACKER_STREAM: "sensor_msgs/msg/PointCloud2",
    JOINT_STATES: "sensor_msgs/msg/JointState",
}
"""The message type of each campaign topic (every /calibration/sweep_<k>/pose is a "pose")."""
_STREAM_TOPICS = (SEQUENCER_SWEEP, TRACKER_STREAM, JOINT_STATES)
"""What a continuous sweep is paired from."""


def read_campaign(path: Path, in_progress: bool = False) -> RecordedCampaign:
    """The plan (from /sequencer/plan) and the readings paired with their poses, and a continuous sweep's
    stream, joint states and events.

    in_progress reads a bag still being recorded (or interrupted): every complete record so far (what a
    restarted identification node recovers).
    """
    if in_progress:
        if not bag_files(path):
            raise NoCampaignYetError(f"{path}: no recording there yet")
        messages = list(recorded_messages(path))
        topics = {m.topic for m in messages}
    else:
        bag = BagReader(path)
        topics = set(bag.topics)
    if PLAN not in topics:
        raise NoCampaignYetError(f"{path}: the bag has no {PLAN}: it is not a campaign recording (record {PLAN} too)")
    pose_topics = {t for t in topics if sweep_of_pose_topic(t) is not None}
    swept = all(t in topics for t in _STREAM_TOPICS)
    if not swept and (TRACKER_POINT not in topics or not pose_topics):
        raise NoCampaignYetError(
            f"{path}: the bag has no {TRACKER_POINT} or no /calibration/sweep_<k>/pose, nor a continuous sweep's "
            f"{', '.join(_STREAM_TOPICS)}: nothing to identify"
        )
    wanted = {PLAN, TRACKER_POINT, TRACKER_POINT_COVARIANCE, *pose_topics, *(_STREAM_TOPICS if swept else ())}
    if not in_progress:
        messages = list(bag.messages(wanted))
    for message in messages:
        expected = _CAMPAIGN_TYPES.get(message.topic) or _CAMPAIGN_TYPES["pose"]
        if message.topic in wanted and message.type_name != expected:
            raise BagError(
                f"{path}: {message.topic} carries {message.type_name or 'an unknown type'}, a campaign records "
                f"{expected} there: not a campaign bag of this package"
            )
    plan_text = next(decode(m.data, m.type_name).data for m in messages if m.topic == PLAN)
    try:
        plan, names = plan_from_document(load_yaml(plan_text or ""), path / PLAN.lstrip("/"))
    except (yaml.YAMLError, PlanFileError) as error:
        raise BagError(f"{path}: the recorded plan is unusable ({error})") from None
    tied = TiedPoints(plan.joint_types)
    paired = plan.continuous and swept
    stream = SweepStream(plan, names, campaign_id_of(plan_text)) if paired else None
    decoded = wanted if stream is not None else wanted - set(_STREAM_TOPICS)
    set_aside: list[str] = []
    for message in messages:
        if message.topic == PLAN or message.topic not in decoded:
            continue
        msg = decode(message.data, message.type_name)
        if message.topic == TRACKER_POINT:
            tied.add_reading(stamp_ns(msg.header.stamp), msg.header.frame_id, (msg.point.x, msg.point.y, msg.point.z))
        elif message.topic in pose_topics:
            tied.add_pose(stamp_ns(msg.header.stamp), sweep_of_pose_topic(message.topic) or 0, msg.position,
                          msg.velocity, msg.effort)  # fmt: skip
        elif message.topic == TRACKER_POINT_COVARIANCE:
            covariance = np.asarray(msg.pose.covariance, dtype=float).reshape(6, 6)[:3, :3]
            tied.add_covariance(stamp_ns(msg.header.stamp), covariance)
        elif stream is not None:
            reason = _add_to_stream(stream, message.topic, msg)
            set_aside += [reason] if reason else []
    return RecordedCampaign(plan, names, tied, plan_text, stream, tuple(set_aside))


def _add_to_stream(stream: SweepStream, topic: str, msg: Any) -> str | None:
    """A recorded message of a continuous sweep into its stream; why it was set aside, if it was."""
    if topic == JOINT_STATES:
        stream.joint_state(msg.name, stamp_ns(msg.header.stamp), msg.position)
        return None
    try:
        if topic == SEQUENCER_SWEEP:
            return stream.event(SweepEvent.decode(msg.data, f"a {topic} message"))
        stamps, p = stream_points(stamp_ns(msg.header.stamp), np.asarray(msg.data, dtype=np.uint8).tobytes())
    except SweepEventError as error:
        return f"{error}; set aside"
    except StreamError as error:
        return f"a {topic} message: {error}; set aside"
    return stream.batch(stamps, p, msg.header.frame_id)


def write_campaign_bag(path: Path, points: PointSet, joint_names: tuple[str, ...], start_ns: int) -> None:
    """A campaign bag of points measured elsewhere (a CSV): the plan of their stops, one reading and
    one tied pose per point, one second apart from start_ns."""
    store = jazzy_typestore()
    types = store.types
    plan = Plan(points.joint_types, points.sweep, points.q)
    writer = BagWriter(path, {"recorded_by": "scara_cpa_ros bag from-csv"})
    # The graph's QoS: latched (depth 1) for the plan, tied (depth 1000) for the data.
    writer.add_topic(PLAN, "std_msgs/msg/String", [offered_qos(1)])
    writer.add_topic(TRACKER_POINT, "geometry_msgs/msg/PointStamped", [offered_qos(1000)])
    for joint in sorted(set(int(s) for s in points.sweep)):
        writer.add_topic(sweep_pose_topic(joint), "sensor_msgs/msg/JointState", [offered_qos(1000)])
    # A campaign of its own, as a sequencer's: a calibration identified from the bag names it.
    plan_text = with_campaign_id(yaml.safe_dump(plan_document(plan, joint_names), sort_keys=False), uuid.uuid4().hex)
    writer.write(
        PLAN, start_ns, bytes(store.serialize_cdr(types["std_msgs/msg/String"](data=plan_text), "std_msgs/msg/String"))
    )
    for i, (sweep, q, p) in enumerate(zip(points.sweep, points.q, points.p_tracker, strict=True)):
        t = start_ns + (i + 1) * 1_000_000_000
        sec, nanosec = stamp_parts(t)
        header = types["std_msgs/msg/Header"](
            stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
            frame_id=TRACKER_FRAME,
        )
        point = types["geometry_msgs/msg/Point"](x=float(p[0]), y=float(p[1]), z=float(p[2]))
        reading = types["geometry_msgs/msg/PointStamped"](header=header, point=point)
        writer.write(TRACKER_POINT, t, bytes(store.serialize_cdr(reading, "geometry_msgs/msg/PointStamped")))
        pose_header = types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
                                                    frame_id="")  # fmt: skip
        pose = types["sensor_msgs/msg/JointState"](
            header=pose_header, name=list(joint_names), position=np.asarray(q, float),
            velocity=np.zeros(len(q)) if points.approach is None else points.approach[i], effort=np.zeros(0),
        )  # fmt: skip
        writer.write(sweep_pose_topic(int(sweep)), t, bytes(store.serialize_cdr(pose, "sensor_msgs/msg/JointState")))
    writer.close()
