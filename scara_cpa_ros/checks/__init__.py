"""Hardware checks before a campaign: a tracker driver and a robot against their contracts, free of ROS."""

from scara_cpa_ros.checks.robot_check import JointSample, Move, RobotObservation, robot_clauses, settle_times
from scara_cpa_ros.checks.tracker_check import (
    Exchange,
    Reading,
    Status,
    TrackerFigures,
    TrackerObservation,
    tracker_clauses,
    tracker_figures,
)
from scara_cpa_ros.checks.verdict import Clause, all_passed

__all__ = [
    "Clause",
    "Exchange",
    "JointSample",
    "Move",
    "Reading",
    "RobotObservation",
    "Status",
    "TrackerFigures",
    "TrackerObservation",
    "all_passed",
    "robot_clauses",
    "settle_times",
    "tracker_clauses",
    "tracker_figures",
]
