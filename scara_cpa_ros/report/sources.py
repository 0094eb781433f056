"""What a report is made of, read from a campaign bag (and the calibration and verification beside it)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from scara_cpa_ros.bag.campaign import RecordedCampaign, read_campaign
from scara_cpa_ros.bag.reader import BagReader, side_files
from scara_cpa_ros.bag.tracker import tracker_name
from scara_cpa_ros.bag.types import decode
from scara_cpa_ros.errors import ReportError, ScaraCpaError
from scara_cpa_ros.files import read_text, read_yaml
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.topics import (
    CALIBRATION_RESULT,
    TRACKER_POINT,
    TRACKER_STATUS,
    TRACKER_STREAM,
    VERIFICATION_RESULT,
    stream_points,
    verification_pose_topic,
)
from scara_cpa_ros.verification.document import VerificationDocument


@dataclass(frozen=True)
class ReportSources:
    bag: Path
    campaign: RecordedCampaign
    calibration: CalibrationDocument
    """The calibration document the campaign published (calibration_file.md)."""
    verification: VerificationDocument | None
    """The pose test's document (verification.md), None for a campaign without one."""
    readings: dict[int, np.ndarray]
    """Every reading on /laser_tracker/point by its stamp, tracker frame, m."""
    nominal_poses: list[tuple[int, np.ndarray]]
    """The pose test's nominal pass: (reading stamp, joints commanded), in order."""
    stream_ns: np.ndarray
    """(n,) stamps of the continuous readings, ns."""
    stream_p: np.ndarray
    """(n, 3) the continuous readings, tracker frame, m."""
    tracker: str
    """The tracker's instrument and node, as its status gives them; '' when the bag has none."""
    start_ns: int | None


def _last_json(bag: BagReader, topic: str) -> Any:
    texts = [decode(m.data, m.type_name).data for m in bag.messages({topic})]
    if not texts:
        return None
    try:
        return json.loads(texts[-1])
    except ValueError:
        raise ReportError(f"{bag.path}: the last message on {topic} is not JSON: the bag is not a campaign's") from None


def _calibration(bag: BagReader) -> CalibrationDocument:
    document = _last_json(bag, CALIBRATION_RESULT)
    where = bag.path / CALIBRATION_RESULT.lstrip("/")
    beside = side_files(bag.path)[0]
    if document is None and beside.exists():
        document, where = read_yaml(beside, ReportError, f"{beside}: no such calibration file"), beside
    if document is None:
        raise ReportError(
            f"{bag.path}: no calibration on {CALIBRATION_RESULT} and no {beside.name} beside it: identify it first "
            f"(scara-cpa identify {bag.path} --output {beside})"
        )
    try:
        return decode_calibration(document, str(where))
    except ScaraCpaError as error:
        raise ReportError(f"{bag.path}: the campaign's calibration is unusable: {error}") from None


def _verification(bag: BagReader) -> VerificationDocument | None:
    document = _last_json(bag, VERIFICATION_RESULT)
    beside = side_files(bag.path)[1]
    where = bag.path / VERIFICATION_RESULT.lstrip("/") if document is not None else beside
    if document is None and beside.exists():
        try:
            document = json.loads(read_text(beside))
        except (OSError, ValueError) as error:
            raise ReportError(f"{beside}: not a verification document ({error})") from None
    return None if document is None else VerificationDocument.decode(document, str(where))


def read_sources(path: Path) -> ReportSources:
    """Everything a report shows, from the bag at `path`; a ReportError (or BagError) says what is missing."""
    campaign = read_campaign(path)
    bag = BagReader(path)
    calibration = _calibration(bag)
    readings, poses, tracker = {}, [], ""
    stamps, points = [np.zeros(0, np.int64)], [np.zeros((0, 3))]
    for message in bag.messages({TRACKER_POINT, TRACKER_STREAM, TRACKER_STATUS, verification_pose_topic("nominal")}):
        msg = decode(message.data, message.type_name)
        if message.topic == TRACKER_POINT:
            readings[stamp_ns(msg.header.stamp)] = np.array([msg.point.x, msg.point.y, msg.point.z])
        elif message.topic == TRACKER_STREAM:
            t, p = stream_points(stamp_ns(msg.header.stamp), np.asarray(msg.data, dtype=np.uint8).tobytes())
            stamps.append(t)
            points.append(p)
        elif message.topic == TRACKER_STATUS:
            tracker = tracker or next((tracker_name(s) for s in msg.status), "")
        else:
            poses.append((stamp_ns(msg.header.stamp), np.array(msg.position, dtype=float)))
    start = bag.info.get("starting_time", {}).get("nanoseconds_since_epoch")
    return ReportSources(path, campaign, calibration, _verification(bag), readings, poses,
                         np.concatenate(stamps), np.concatenate(points), tracker, start)  # fmt: skip
