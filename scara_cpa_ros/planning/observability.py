"""What a plan buys before it is measured: the vector model's predicted covariance, its condition number and
the predicted position uncertainty over the robot's joint ranges, for a tracker of a given noise."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import IdentifiabilityError, SweepError
from scara_cpa_ros.identification.adjustment import refuse_if_unidentifiable, vector_free
from scara_cpa_ros.identification.chunked import ChunkedResiduals
from scara_cpa_ros.identification.identify import two_speeds
from scara_cpa_ros.identification.reversal_test import reversal_test_joints
from scara_cpa_ros.identification.shared_errors import SharedErrors
from scara_cpa_ros.identification.sweep_pairing import MIN_JOINT_STATES, MIN_READINGS
from scara_cpa_ros.identification.sweeps import check_motion
from scara_cpa_ros.identification.uncertainty import position_jacobian
from scara_cpa_ros.model.vector_model import PRISMATIC, VectorModel
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.sequencing.plan import JOINT_STATE_RATE_HZ, STREAM_RATE_HZ, Plan, continuous_poses
from scara_cpa_ros.sequencing.standstill import recorded_at_stops

DEFAULT_NOISE_M = 1e-5
"""Per coordinate, one standard deviation: a laser tracker at 2-3 m (15 um + 6 um/m as a 95 % bound)."""
CHECK_POSES = 2000
"""Poses drawn over the joint ranges where the position uncertainty is taken (seeded: the same each run)."""


@dataclass(frozen=True)
class PlanFigures:
    stops: int
    predicted_std: dict[str, float]
    """Per free parameter and base component, SI."""
    condition_number: float
    """Of the column-scaled Jacobian at the nominal robot."""
    position_u_max_m: float
    position_u_mean_m: float
    """The standard uncertainty of the predicted position (root of the trace of its covariance) over the
    check poses: the largest and the mean, m."""
    lost_motion_identifiable: bool | None
    """Whether identify --joint-errors can tell the joints' lost motion from the clock offset (some joint swept
    at two speeds); None for a plan without continuous sweeps."""
    reversal_tested: tuple[int, ...] = ()
    """The joints of which the plan's stops hold a reversal test (identify fits their take-up travel)."""


def lost_motion_identifiable(plan: Plan) -> bool:
    """Whether a plan sweeps some joint continuously at two speeds: at one speed, a joint's lost motion and the
    tracker's clock offset both shift its readings each way alike (only the offset grows with the speed), so
    identify --joint-errors needs such a joint."""
    joints = {s.joint for s in plan.continuous}
    return any(two_speeds(np.array([s.speed for s in plan.continuous if s.joint == k])) for k in joints)


def check_poses(robot: RobotDescription, count: int = CHECK_POSES, seed: int = 0) -> np.ndarray:
    """(count, n) poses uniform over the joint limits; revolute joints over at most one turn (a tool roll of
    two turns repeats itself)."""
    lower, upper = robot.lower, robot.upper.copy()
    revolute = np.array([j.type != PRISMATIC for j in robot.joints])
    upper[revolute] = np.minimum(upper[revolute], lower[revolute] + 2 * np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, (count, len(lower)))


def plan_names(joint_types: tuple[str, ...], plan: Plan) -> list[str]:
    """What a campaign of the plan identifies: the vector model's free parameters and base components, and
    the time offset when the plan sweeps continuously."""
    return vector_free(joint_types, continuous=bool(plan.continuous))


def _problem(model: VectorModel, names: list[str], points: PointSet) -> ChunkedResiduals:
    """The adjustment of `names` at the planned points (their targets where `model` puts them)."""
    return ChunkedResiduals(model, names, points)


def _jacobian(model: VectorModel, names: list[str], plan: Plan) -> np.ndarray:
    """At the plan's stops, and at each reading of its continuous sweeps at the tracker's rate."""
    problem = _problem(model, names, _planned_points(plan))
    return problem.jacobian(problem.start())


def check_identifiable(plan: Plan, robot: RobotDescription, path: Path) -> None:
    """Refuses, with an IdentifiabilityError naming the plan file, a plan from which the vector model of the
    robot (at its nominal geometry) cannot be identified: the one check of `plan --evaluate`, `campaign
    --check` and the campaign."""
    names = plan_names(robot.joint_types, plan)
    try:
        check_motion(_planned_points(plan))
        _check_steady_parts(plan)
        refuse_if_unidentifiable(_jacobian(robot.nominal_model(), names, plan), names)
    except (IdentifiabilityError, SweepError) as error:
        raise IdentifiabilityError(f"{path}: the plan cannot identify the robot: {error}") from None


def _check_steady_parts(plan: Plan) -> None:
    """Each continuous sweep at constant speed long enough, each way, for the joint states and readings that
    pairing it needs (identification.sweep_stream)."""
    needed_s = max(MIN_JOINT_STATES / JOINT_STATE_RATE_HZ, MIN_READINGS / STREAM_RATE_HZ)
    for number, sweep in enumerate(plan.continuous, start=1):
        steady_s = (sweep.high - sweep.low) / sweep.speed
        if steady_s < needed_s:
            raise IdentifiabilityError(
                f"continuous sweep {number} (joint {sweep.joint}) runs at constant speed for {steady_s:.3f} s each "
                f"way, at least {needed_s:.3f} s is needed ({MIN_JOINT_STATES} joint states at "
                f"{JOINT_STATE_RATE_HZ:g} Hz): lower its speed or widen it"
            )


def _planned_points(plan: Plan) -> PointSet:
    """The joint values (and speeds) the identification will judge: the stops', and the readings' of each
    continuous sweep at constant speed at the tracker's rate (where the target will be does not count: none is
    measured)."""
    if not plan.continuous:
        return PointSet.from_arrays(plan.sweep, plan.q, np.zeros((len(plan.q), 3)), plan.joint_types)
    labels, moving, speeds = continuous_poses(plan.continuous, STREAM_RATE_HZ)
    sweep, q = np.concatenate([plan.sweep, labels]), np.vstack([plan.q, moving])
    dq = np.vstack([np.zeros_like(plan.q), speeds])
    return PointSet.from_arrays(sweep, q, np.zeros((len(q), 3)), plan.joint_types, dq=dq)


class PlanEvaluator:
    """Evaluates plans for one robot and tracker noise: the nominal robot's Jacobian at the plan's stops."""

    def __init__(self, robot: RobotDescription, noise_m: float = DEFAULT_NOISE_M, check: np.ndarray | None = None):
        self.robot, self.noise_m = robot, noise_m
        self.model = robot.nominal_model()
        self.names = vector_free(robot.joint_types)
        self.check = check_poses(robot) if check is None else check
        # The nominal base frame is the tracker's: the position's uncertainty is the same in either.
        self._check_jacobian = position_jacobian(self.model, tuple(self.names), self.check, "tracker")

    def covariance(self, plan: Plan) -> tuple[np.ndarray, float]:
        """The predicted covariance of plan_names (the free parameters, then the time offset of a continuous
        plan), and the condition number; an IdentifiabilityError when the plan cannot identify them."""
        names = plan_names(self.robot.joint_types, plan)
        points = _planned_points(plan)
        shared = SharedErrors.of(points, len(names))
        problem = ChunkedResiduals(self.model, names, points, shared=shared)
        x = problem.start()
        J = problem.jacobian(x)
        condition = refuse_if_unidentifiable(J, names)
        # From J's SVD, not the inverse of J^T J: that squares a condition of up to 1e8 beyond what a float
        # holds, and can give a negative variance.
        _, s, Vt = np.linalg.svd(J, full_matrices=False)
        # A continuous sweep's readings share the rest errors of the joints it holds still, which no number
        # of readings averages out, only more sweeps do: as the identification's covariance counts them.
        effects = None if shared is None else problem.factor(x).effects
        shared_covariance = 0.0 if shared is None or effects is None else shared.covariance(effects, J.T @ J)
        return self.noise_m**2 * (Vt.T / s**2) @ Vt + shared_covariance, condition

    def position_u(self, covariance: np.ndarray) -> np.ndarray:
        """(check poses,) standard uncertainty of the predicted position at each check pose, m (the time
        offset's part of a continuous plan's covariance left out: a pose's position does not depend on it)."""
        free = len(self.names)
        covariance = covariance[:free, :free]
        J = self._check_jacobian
        return np.asarray(np.sqrt(np.einsum("nik,kl,nil->n", J, covariance, J, optimize=True)))

    def worst_u(self, plan: Plan) -> float:
        """The largest predicted position uncertainty over the check poses (inf for a plan that cannot
        identify): the planner's criterion."""
        try:
            covariance, _ = self.covariance(plan)
        except IdentifiabilityError:
            return np.inf
        return float(self.position_u(covariance).max())

    def figures(self, plan: Plan) -> PlanFigures:
        covariance, condition = self.covariance(plan)
        u = self.position_u(covariance)
        names = plan_names(self.robot.joint_types, plan)
        std = dict(zip(names, map(float, np.sqrt(np.diag(covariance))), strict=True))
        identifiable = lost_motion_identifiable(plan) if plan.continuous else None
        tested = reversal_test_joints(plan.joint_types, *recorded_at_stops(plan.q, plan.joint_types))
        return PlanFigures(len(plan) + plan.readings(), std, condition, float(u.max()), float(u.mean()), identifiable,
                           tested)  # fmt: skip
