"""What a campaign's bag says of its tracker: the instrument and its driver, from the statuses recorded."""

from __future__ import annotations

from typing import Any

from scara_cpa_ros.bag.reader import BagReader
from scara_cpa_ros.bag.types import decode
from scara_cpa_ros.errors import StatusError
from scara_cpa_ros.status import Level, StatusReport, TrackerStatus
from scara_cpa_ros.topics import TRACKER_STATUS


def tracker_name(status: Any) -> str:
    """The instrument (its TrackerStatus's `instrument`) with the node that publishes its status (a recorded
    diagnostic_msgs/DiagnosticStatus), or that node alone; that node alone too for a status that is not a
    tracker driver's."""
    values = {kv.key: kv.value for kv in status.values}
    try:
        instrument = TrackerStatus.from_report(StatusReport(Level.OK, status.message, values)).instrument
    except StatusError:
        instrument = ""
    return f"{instrument} ({status.hardware_id})" if instrument else status.hardware_id


def recorded_tracker(bag: BagReader) -> str | None:
    """The tracker named by the first status recorded on /laser_tracker/status; None when there is none."""
    statuses = (decode(m.data, m.type_name) for m in bag.messages({TRACKER_STATUS}))
    return next((tracker_name(s) for message in statuses for s in message.status), None)
