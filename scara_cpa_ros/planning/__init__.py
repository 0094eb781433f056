"""Campaign planning: what a plan's measurements will buy (observability) and a plan designed for a robot."""

from scara_cpa_ros.planning.design import DesignedSweep, Spacing, design, designed_plan, plan_text
from scara_cpa_ros.planning.observability import DEFAULT_NOISE_M, PlanEvaluator, PlanFigures, check_poses

__all__ = [
    "DEFAULT_NOISE_M",
    "DesignedSweep",
    "PlanEvaluator",
    "PlanFigures",
    "Spacing",
    "check_poses",
    "design",
    "designed_plan",
    "plan_text",
]
