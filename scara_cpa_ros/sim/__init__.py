"""Simulation numerics: campaign plans, instrument errors, defective robots (no ROS)."""

from scara_cpa_ros.sim.campaign import (
    PAPER_T_TRACKER_BASE,
    defective,
    four_axis_truth,
    paper_truth,
    simulate_campaign,
    validation_plan,
)
from scara_cpa_ros.sim.instruments import RobotRepeatability, TrackerNoise
from scara_cpa_ros.sim.plan import Plan, sweep_plan

__all__ = [
    "PAPER_T_TRACKER_BASE",
    "Plan",
    "RobotRepeatability",
    "TrackerNoise",
    "defective",
    "four_axis_truth",
    "paper_truth",
    "simulate_campaign",
    "sweep_plan",
    "validation_plan",
]
