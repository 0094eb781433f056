"""Names every node and tool agree on: topics, services, frames (documented in msg_docs/topics.md)."""

TRACKER_FRAME = "laser_tracker"
BASE_FRAME = "scara_base"

JOINT_STATES = "/scara/joint_states"
JOINT_COMMAND = "/scara/joint_command"
SIM_TRUE_TARGET = "/sim/true_target"
"""Simulation only: the target's true position, from the simulated robot to the simulated tracker."""

TRACKER_POINT = "/laser_tracker/point"
TRACKER_MEASURE = "/laser_tracker/measure"
TRACKER_STATUS = "/laser_tracker/status"

PLAN = "/sequencer/plan"
SEQUENCER_STATUS = "/sequencer/status"
SEQUENCER_START = "/sequencer/start"
SEQUENCER_PAUSE = "/sequencer/pause"
SEQUENCER_ABORT = "/sequencer/abort"

CALIBRATION_RESULT = "/calibration/result"
CALIBRATION_BASE = "/calibration/base_in_tracker"
CALIBRATION_AXES = "/calibration/joint_axes"
CALIBRATION_STATUS = "/calibration/status"
CALIBRATION_MARKERS = "/calibration/markers"
CALIBRATION_IDENTIFY = "/calibration/identify"


def sweep_pose_topic(joint: int) -> str:
    """Where the sequencer ties each accepted reading of joint `joint`'s sweep to its pose."""
    return f"/calibration/sweep_{joint}/pose"


def sweep_of_pose_topic(topic: str) -> int | None:
    prefix, suffix = "/calibration/sweep_", "/pose"
    if topic.startswith(prefix) and topic.endswith(suffix) and topic[len(prefix) : -len(suffix)].isdigit():
        return int(topic[len(prefix) : -len(suffix)])
    return None
