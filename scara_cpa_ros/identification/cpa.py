"""Circle Point Analysis: the vector model built from the sweeps' planes, circles and lines (section 5).

The construction walks the chain from joint 1. For each revolute joint j it works in the frame
F_j = R_j turned by q_j (not yet by dtheta_j), in which every later element is fixed: the next
revolute axis, measured in its own sweep, crosses the plane of F_j at the point that gives
a_j and dtheta_j (eq. 14; for the last revolute joint the target's circle gives them, and its
height the offset d, eq. 13); the later axes' directions then give their I and J. Joint 1's
dtheta is finally turned into the base frame (x1 along x1' at q1 = 0, dtheta1 = 0).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import RigidTransform, Rotation

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import SweepError
from scara_cpa_ros.identification.sweeps import RevoluteSweep, Sweep, SweepLimits, circular_mean, fit_sweeps
from scara_cpa_ros.identification.time_offset import (
    check_both_directions,
    check_plausible_offset,
    moving_sweeps,
    time_offset_estimate,
)
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE, VectorModel, axis_frame, rotation_z, turned_about_z


@dataclass(frozen=True)
class CpaResult:
    model: VectorModel
    sweeps: dict[int, Sweep]
    time_offset_s: float | None = None
    """For a continuous campaign's points: the clock offset the sweeps' phases give (time_offset), at
    which the construction was made; None for a stopped robot's."""


class _JointFrame:
    """Maps tracker coordinates into F_j, for a partly identified model, at given poses."""

    def __init__(self, model: VectorModel, joint: int) -> None:
        self.model = model
        self.joint = joint

    def _frame(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.atleast_2d(q)
        frames = self.model.frames(q)
        R_base_F = turned_about_z(frames.R_base_joint[self.joint - 1], q[:, self.joint - 1])
        R_tracker_F = self.model.T_tracker_base.rotation.as_matrix() @ R_base_F
        p_tracker_F = self.model.T_tracker_base.apply(frames.p_base_joint[self.joint - 1])
        return R_tracker_F, p_tracker_F

    def point(self, q: np.ndarray, p_tracker: np.ndarray) -> np.ndarray:
        """(N, 3) p_F: tracker-frame points in F_joint."""
        R_tracker_F, p_tracker_F = self._frame(q)
        return np.asarray(np.einsum("nji,nj->ni", R_tracker_F, np.atleast_2d(p_tracker) - p_tracker_F))

    def vector(self, q: np.ndarray, v_tracker: np.ndarray) -> np.ndarray:
        """(N, 3) v_F: tracker-frame directions in F_joint."""
        R_tracker_F, _ = self._frame(q)
        return np.asarray(np.einsum("nji,nj->ni", R_tracker_F, np.atleast_2d(v_tracker)))


def _revolute(sweeps: dict[int, Sweep], joint: int) -> RevoluteSweep:
    """The sweep of a revolute joint (fit_sweeps fits a circle for each)."""
    sweep = sweeps[joint]
    assert isinstance(sweep, RevoluteSweep)
    return sweep


def _pose(sweep: Sweep) -> np.ndarray:
    """The sweep's pose of the fixed joints (the moving joint's value is not used)."""
    return np.asarray(np.median(sweep.points.q, axis=0))


def _crossing(p_F_axis: np.ndarray, axis_F: np.ndarray, joint: int, next_joint: int) -> np.ndarray:
    """Where the axis of next_joint (a point and direction in F_joint) crosses the plane z = 0 of F_joint."""
    if abs(axis_F[2]) < 0.5:
        raise SweepError(
            f"axis {next_joint} is more than 60 deg from axis {joint}: this model is for nominally parallel SCARA axes"
        )
    return np.asarray(p_F_axis - p_F_axis[2] / axis_F[2] * axis_F)


def _directions(model: VectorModel, dtheta: float, axes_F: dict[int, np.ndarray]) -> VectorModel:
    """I and J of the axes after a revolute joint, from their directions in its frame F_joint.

    Each later axis's I, J are its coordinates in the frame before it, R'_joint for the first (F_joint
    turned by dtheta), then the frame of each prismatic joint in between (which does not turn).
    """
    R_F_parent = rotation_z(np.array([dtheta]))[0]
    updates: dict[str, float] = {}
    for later, axis_F in sorted(axes_F.items()):
        axis_parent = R_F_parent.T @ axis_F
        if axis_parent[2] <= 0:
            raise SweepError(
                f"axis {later} points against the previous axis (K = {axis_parent[2]:.3f}): the positive direction "
                f"of joint {later} is reversed in the data; flip the sign of its values"
            )
        axis_parent /= np.linalg.norm(axis_parent)
        updates[f"I{later}"], updates[f"J{later}"] = float(axis_parent[0]), float(axis_parent[1])
        R_F_parent = R_F_parent @ axis_frame(axis_parent[0], axis_parent[1])
    return model.with_parameters(**updates)


def absorb_dtheta1(model: VectorModel) -> VectorModel:
    """The gauge convention of the paper: x1 along x1' at q1 = 0, so dtheta1 = 0 (same robot)."""
    turn = RigidTransform.from_rotation(Rotation.from_euler("z", model.parameters["dtheta1"]))
    return model.with_base(model.T_tracker_base * turn).with_parameters(dtheta1=0.0)


def cpa(points: PointSet, limits: SweepLimits | None = None) -> CpaResult:
    """The paper's geometric construction, generalised to a chain of revolute and prismatic joints. For a
    continuous campaign's points, made at the clock offset their sweeps' phases give."""
    if not moving_sweeps(points):
        return _construction(fit_sweeps(points, limits), points.joint_types)
    check_both_directions(points)
    sweeps = fit_sweeps(points, limits)
    offset = time_offset_estimate(sweeps)
    check_plausible_offset(offset, "the sweeps' phases")
    # A sweep's plane and circle (or line) are of the readings alone: at the offset only its joint values move.
    shifted = {k: replace(s, points=s.points.at_time_offset(offset)) for k, s in sweeps.items()}
    return CpaResult(_construction(shifted, points.joint_types).model, shifted, offset)


def _construction(sweeps: dict[int, Sweep], types: tuple[str, ...]) -> CpaResult:
    n = len(types)
    first = sweeps[1]
    if not isinstance(first, RevoluteSweep):
        raise SweepError(
            "joint 1 is prismatic: CPA takes the base frame from joint 1's circle, so joint 1 must be revolute"
        )
    # The base frame: z1 along axis 1, x1 along the joint-1 circle's in-plane axis (turned later, by dtheta1).
    z1_tracker, x1_tracker = first.circle.normal, first.circle.u
    R_tracker_base = Rotation.from_matrix(np.column_stack([x1_tracker, np.cross(z1_tracker, x1_tracker), z1_tracker]))
    model = VectorModel.zero(types, RigidTransform.from_components(first.circle.centre, R_tracker_base))
    revolutes = [k for k, kind in enumerate(types, start=1) if kind == REVOLUTE]
    for index, joint in enumerate(revolutes):
        next_revolute = revolutes[index + 1] if index + 1 < len(revolutes) else None
        F_joint = _JointFrame(model, joint)
        between = range(joint + 1, next_revolute if next_revolute is not None else n + 1)
        axes_F = {p: F_joint.vector(_pose(sweeps[p]), sweeps[p].axis_direction)[0] for p in between}
        if next_revolute is not None:
            next_sweep = _revolute(sweeps, next_revolute)
            pose = _pose(next_sweep)
            p_F_next_axis = F_joint.point(pose, next_sweep.axis_point)[0]
            axes_F[next_revolute] = F_joint.vector(pose, next_sweep.axis_direction)[0]
            # The next axis as it is with the prismatic joints in between at zero.
            p_F_next_axis -= sum((pose[p - 1] * axes_F[p] for p in between), np.zeros(3))
            p_F_crossing = _crossing(p_F_next_axis, axes_F[next_revolute], joint, next_revolute)
        else:
            sweep = _revolute(sweeps, joint)
            pose = _pose(sweep)
            # The target in F_joint: the circle's radius (a), the height of its centre (d, eq. 13), and
            # the mean angle of the projected points about the axis (dtheta, the paper's angle at q = 0
            # averaged over the sweep).
            height = F_joint.point(pose, sweep.circle.centre)[0, 2]
            p_F_sweep = F_joint.point(sweep.points.q, sweep.points.p_tracker)
            angle = circular_mean(np.arctan2(p_F_sweep[:, 1], p_F_sweep[:, 0]))
            radius = sweep.circle.radius
            p_F_target = np.array([radius * np.cos(angle), radius * np.sin(angle), height])
            p_F_target -= sum((pose[p - 1] * axes_F[p] for p in between), np.zeros(3))
            last_axis_F = axes_F[n] if types[-1] == PRISMATIC else np.array([0.0, 0.0, 1.0])
            offset = p_F_target[2] / last_axis_F[2]
            p_F_crossing = p_F_target - offset * last_axis_F
            model = model.with_parameters(**{f"d{n}": float(offset)})
        dtheta = float(np.arctan2(p_F_crossing[1], p_F_crossing[0]))
        a = float(np.hypot(p_F_crossing[0], p_F_crossing[1]))
        model = model.with_parameters(**{f"a{joint}": a, f"dtheta{joint}": dtheta})
        model = _directions(model, dtheta, axes_F)
    return CpaResult(absorb_dtheta1(model), sweeps)
