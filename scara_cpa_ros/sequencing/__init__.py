"""The campaign's sequence, free of ROS: the plan, the stopped-robot rule, the sequencer's state machine."""

from scara_cpa_ros.sequencing.continuous import (
    APPROACH_M,
    APPROACH_RAD,
    Event,
    SweepEvent,
    approach_pose,
    start_pose,
    sweep_trajectory,
)
from scara_cpa_ros.sequencing.feasibility import (
    StopTiming,
    campaign_duration_s,
    check_plan_fits,
    read_plan_for_robot,
)
from scara_cpa_ros.sequencing.plan import ContinuousSweep, Plan, sweep_plan
from scara_cpa_ros.sequencing.plan_file import (
    campaign_id_of,
    four_axis_plan,
    paper_plan,
    plan_document,
    plan_from_document,
    read_plan,
    with_campaign_id,
)
from scara_cpa_ros.sequencing.progress import ProgressFile, SavedProgress, TiedStop
from scara_cpa_ros.sequencing.sequencer import (
    Action,
    CommandPose,
    CommandSweep,
    RequestMeasurement,
    Sequencer,
    SwitchContinuous,
    TiePose,
)
from scara_cpa_ros.sequencing.standstill import (
    DEFAULT_DWELL_S,
    FAST_POINT_S,
    StandstillDetector,
    StoppedRobotRule,
    Timing,
)
from scara_cpa_ros.sequencing.status import SequencerStatus, State

__all__ = [
    "APPROACH_M",
    "APPROACH_RAD",
    "DEFAULT_DWELL_S",
    "FAST_POINT_S",
    "Action",
    "CommandPose",
    "CommandSweep",
    "ContinuousSweep",
    "Event",
    "Plan",
    "ProgressFile",
    "RequestMeasurement",
    "SavedProgress",
    "Sequencer",
    "SequencerStatus",
    "StandstillDetector",
    "State",
    "StopTiming",
    "StoppedRobotRule",
    "SweepEvent",
    "SwitchContinuous",
    "TiePose",
    "TiedStop",
    "Timing",
    "approach_pose",
    "campaign_duration_s",
    "campaign_id_of",
    "check_plan_fits",
    "four_axis_plan",
    "paper_plan",
    "plan_document",
    "plan_from_document",
    "read_plan",
    "read_plan_for_robot",
    "start_pose",
    "sweep_plan",
    "sweep_trajectory",
    "with_campaign_id",
]
