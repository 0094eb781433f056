"""Simulation numerics: instrument errors, joint motion, defective robots, simulated campaigns (no ROS)."""

from scara_cpa_ros.sim.campaign import (
    defective,
    four_axis_truth,
    paper_T_tracker_base,
    paper_truth,
    simulate_campaign,
    validation_plan,
)
from scara_cpa_ros.sim.instruments import RobotRepeatability, TrackerNoise

__all__ = [
    "RobotRepeatability",
    "TrackerNoise",
    "defective",
    "four_axis_truth",
    "paper_T_tracker_base",
    "paper_truth",
    "simulate_campaign",
    "validation_plan",
]
