"""The campaign's sequence, free of ROS: the plan, the stopped-robot rule, the sequencer's state machine."""

from scara_cpa_ros.sequencing.plan import Plan, sweep_plan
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
    Answer,
    CommandPose,
    Level,
    Log,
    PublishStatus,
    RequestMeasurement,
    Sequencer,
    State,
    TiePose,
    Timing,
)
from scara_cpa_ros.sequencing.standstill import StandstillDetector

__all__ = [
    "Action",
    "Answer",
    "CommandPose",
    "Level",
    "Log",
    "Plan",
    "ProgressFile",
    "PublishStatus",
    "RequestMeasurement",
    "SavedProgress",
    "Sequencer",
    "StandstillDetector",
    "State",
    "TiePose",
    "TiedStop",
    "Timing",
    "campaign_id_of",
    "four_axis_plan",
    "paper_plan",
    "plan_document",
    "plan_from_document",
    "read_plan",
    "sweep_plan",
    "with_campaign_id",
]
