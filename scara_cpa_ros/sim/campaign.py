"""A simulated stopped-robot campaign: true robot, plan, instruments -> tracker points."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE, VectorModel
from scara_cpa_ros.sequencing.plan import STREAM_RATE_HZ, Plan
from scara_cpa_ros.sequencing.standstill import recorded_at_stops
from scara_cpa_ros.sim.continuous import simulate_continuous
from scara_cpa_ros.sim.instruments import RobotRepeatability, TrackerNoise
from scara_cpa_ros.sim.joint_errors import JointErrors

if TYPE_CHECKING:
    from scipy.spatial.transform import RigidTransform


def paper_T_tracker_base() -> RigidTransform:
    """The paper's Table 2 frame (mm there, m here); Rotation.from_matrix makes its printed entries orthonormal.
    A function, not a constant: made at import, it cost every node's start scipy.spatial (vector_model.rotation_z)."""
    from scipy.spatial.transform import RigidTransform, Rotation

    return RigidTransform.from_components(
        np.array([-295.393, 2044.593, -413.640]) * 1e-3,
        Rotation.from_matrix(
            [[-0.383553, 0.923472, 0.009258], [-0.923519, -0.383539, -0.003396], [0.000415, -0.009853, 0.999951]]
        ),
    )


# The paper's arm (Table 2), with a joint-1 zero offset, which the gauge absorbs.
_PAPER_ARM = {"a1": 0.325034, "dtheta1": 2.0e-4, "I2": 1.05e-4, "J2": 1.14e-4, "a2": 0.274199, "dtheta2": 2.79e-4}


def paper_truth() -> VectorModel:
    """A 2R arm with the paper's Table 2 geometry."""
    return VectorModel((REVOLUTE, REVOLUTE), {**_PAPER_ARM, "d2": 5.6e-5}, paper_T_tracker_base())


def four_axis_truth() -> VectorModel:
    """A 4-axis SCARA (R-R-P-R): the paper's arm, a slightly tilted quill, a tool 50 mm off the roll axis."""
    return VectorModel(
        (REVOLUTE, REVOLUTE, PRISMATIC, REVOLUTE),
        {
            **_PAPER_ARM,
            "I3": -1.5e-4,
            "J3": 0.8e-4,
            "I4": 2.0e-4,
            "J4": -1.2e-4,
            "a4": 0.05,
            "dtheta4": 4.0e-4,
            "d4": -0.08,
        },
        paper_T_tracker_base(),
    )


def defective(nominal: VectorModel, rng: np.random.Generator) -> VectorModel:
    """A robot like `nominal` with random geometric defects of a SCARA's size."""
    spread = {"a": 1e-4, "d": 1e-4, "dtheta": 5e-4, "I": 2e-4, "J": 2e-4}
    updates = {}
    for name, value in nominal.parameters.items():
        kind = "dtheta" if name.startswith("dtheta") else name[0]
        updates[name] = value + rng.normal(0.0, spread[kind])
    return nominal.with_parameters(**updates)


def simulate_campaign(
    truth: VectorModel,
    plan: Plan,
    rng: np.random.Generator,
    tracker: TrackerNoise | None = None,
    robot: RobotRepeatability | None = None,
    time_offset_s: float = 0.0,
    rate_hz: float = STREAM_RATE_HZ,
    joint_errors: JointErrors | None = None,
) -> PointSet:
    """The points a campaign of `plan` measures on the robot `truth`: its stops tied to the commanded poses,
    then its continuous sweeps' readings at `rate_hz`, the tracker's clock `time_offset_s` ahead; with
    `joint_errors`, the target where each joint's output side puts it (the stops approached in the plan's
    order from every joint at 0)."""
    tracker = tracker or TrackerNoise()
    robot = robot or RobotRepeatability()
    reached = robot.reached(plan.q, truth.joint_types, rng)
    if joint_errors is not None and len(plan.q):
        lag, _ = joint_errors.along(np.vstack([np.zeros(plan.q.shape[1]), plan.q]), np.zeros(plan.q.shape[1]))
        reached = joint_errors.output(reached, lag[1:])
    readings = tracker.measure(truth.target_in_tracker(reached), plan.repeated, rng)
    sides, travels = recorded_at_stops(plan.q, truth.joint_types)
    stopped = PointSet.from_arrays(plan.sweep, plan.q, readings, truth.joint_types,
                                   approach=sides if sides.any() else None,
                                   travel=travels if np.isfinite(travels).any() else None)  # fmt: skip
    if not plan.continuous:
        return stopped
    swept = simulate_continuous(truth, plan.continuous, rng, rate_hz, time_offset_s, tracker, robot, joint_errors)
    return stopped.joined(swept)


def validation_plan(plan: Plan, count: int, rng: np.random.Generator) -> Plan:
    """Random poses within the plan's joint ranges (sweep label 0), for validation away from the sweeps."""
    q = np.vstack([plan.q, *(sweep.ends() for sweep in plan.continuous)])
    low, high = q.min(axis=0), q.max(axis=0)
    return Plan(plan.joint_types, np.zeros(count, dtype=int), rng.uniform(low, high, (count, q.shape[1])))
