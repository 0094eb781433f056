"""Circle Point Analysis: the vector model built from the sweeps' planes, circles and lines (section 5).

The construction walks the chain from joint 1. For each revolute joint j it works in the frame
F_j = R_j turned by q_j (not yet by dtheta_j), in which every later element is fixed: the next
revolute axis, measured in its own sweep, crosses the plane of F_j at the point that gives
a_j and dtheta_j (eq. 14; for the last revolute joint the target's circle gives them, and its
height the offset d, eq. 13); the later axes' directions then give their I and J. Joint 1's
dtheta is finally turned into the base frame (x1 along x1' at q1 = 0, dtheta1 = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import RigidTransform, Rotation

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import SweepError
from scara_cpa_ros.identification.sweeps import RevoluteSweep, Sweep, SweepLimits, circular_mean, fit_sweeps
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE, VectorModel, axis_frame, rotation_z


@dataclass(frozen=True)
class CpaResult:
    model: VectorModel
    sweeps: dict[int, Sweep]


class _JointFrame:
    """Maps tracker coordinates into F_j, for a partly identified model, at given poses."""

    def __init__(self, model: VectorModel, joint: int) -> None:
        self.model = model
        self.joint = joint

    def _frame(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.atleast_2d(q)
        frames = self.model.frames(q)
        R_base_F = frames.R_base_joint[self.joint - 1] @ rotation_z(q[:, self.joint - 1])
        R_tracker_F = self.model.T_tracker_base.rotation.as_matrix() @ R_base_F
        p_tracker_F = self.model.T_tracker_base.apply(frames.p_base_joint[self.joint - 1])
        return R_tracker_F, p_tracker_F

    def point(self, q: np.ndarray, p_tracker: np.ndarray) -> np.ndarray:
        R, p = self._frame(q)
        return np.einsum("nji,nj->ni", R, np.atleast_2d(p_tracker) - p)

    def vector(self, q: np.ndarray, v_tracker: np.ndarray) -> np.ndarray:
        R, _ = self._frame(q)
        return np.einsum("nji,nj->ni", R, np.atleast_2d(v_tracker))


def _pose(sweep: Sweep) -> np.ndarray:
    """The sweep's pose of the fixed joints (the moving joint's value is not used)."""
    return np.median(sweep.points.q, axis=0)


def _crossing(point: np.ndarray, direction: np.ndarray, joint: int, nxt: int) -> np.ndarray:
    """Where a line crosses the plane z = 0 of F_joint."""
    if abs(direction[2]) < 0.5:
        raise SweepError(
            f"axis {nxt} is more than 60 deg from axis {joint}: this model is for nominally parallel SCARA axes"
        )
    return point - point[2] / direction[2] * direction


def _directions(model: VectorModel, joint: int, dtheta: float, z_F: dict[int, np.ndarray]) -> VectorModel:
    """I and J of the axes after revolute joint `joint`, from their directions in F_joint."""
    R_frame = rotation_z(np.array([dtheta]))[0]  # F_joint -> R'_joint
    updates: dict[str, float] = {}
    for later, z in sorted(z_F.items()):
        local = R_frame.T @ z
        if local[2] <= 0:
            raise SweepError(
                f"axis {later} points against the previous axis (K = {local[2]:.3f}): the positive direction of "
                f"joint {later} is reversed in the data; flip the sign of its values"
            )
        local /= np.linalg.norm(local)
        updates[f"I{later}"], updates[f"J{later}"] = float(local[0]), float(local[1])
        R_frame = R_frame @ axis_frame(local[0], local[1])
    return model.with_parameters(**updates)


def absorb_dtheta1(model: VectorModel) -> VectorModel:
    """The gauge convention of the paper: x1 along x1' at q1 = 0, so dtheta1 = 0 (same robot)."""
    turn = RigidTransform.from_rotation(Rotation.from_euler("z", model.parameters["dtheta1"]))
    return model.with_base(model.T_tracker_base * turn).with_parameters(dtheta1=0.0)


def cpa(points: PointSet, limits: SweepLimits | None = None) -> CpaResult:
    """The paper's geometric construction, generalised to a chain of revolute and prismatic joints."""
    sweeps = fit_sweeps(points, limits)
    types = points.joint_types
    n = len(types)
    first = sweeps[1]
    if not isinstance(first, RevoluteSweep):
        raise SweepError(
            "joint 1 is prismatic: CPA takes the base frame from joint 1's circle, so joint 1 must be revolute"
        )
    z1, u = first.circle.normal, first.circle.u
    R_tracker_base = Rotation.from_matrix(np.column_stack([u, np.cross(z1, u), z1]))
    model = VectorModel.zero(types, RigidTransform.from_components(first.circle.centre, R_tracker_base))
    revolutes = [k for k, kind in enumerate(types, start=1) if kind == REVOLUTE]
    for index, joint in enumerate(revolutes):
        nxt = revolutes[index + 1] if index + 1 < len(revolutes) else None
        frame = _JointFrame(model, joint)
        between = range(joint + 1, nxt if nxt is not None else n + 1)
        z_F = {p: frame.vector(_pose(sweeps[p]), sweeps[p].axis_direction)[0] for p in between}
        if nxt is not None:
            pose = _pose(sweeps[nxt])
            axis_point = frame.point(pose, sweeps[nxt].axis_point)[0]
            z_F[nxt] = frame.vector(pose, sweeps[nxt].axis_direction)[0]
            # The next axis as it is with the prismatic joints in between at zero.
            axis_point -= sum((pose[p - 1] * z_F[p] for p in between), np.zeros(3))
            crossing = _crossing(axis_point, z_F[nxt], joint, nxt)
        else:
            sweep = sweeps[joint]
            pose = _pose(sweep)
            # Target in F_joint: the circle's radius (a), height of its centre (d, eq. 13), and the
            # mean angle of the projected points about the axis (dtheta, the paper's angle at q = 0
            # averaged over the sweep).
            height = frame.point(pose, sweep.circle.centre)[0, 2]
            in_frame = frame.point(sweep.points.q, sweep.points.p_tracker)
            angle = circular_mean(np.arctan2(in_frame[:, 1], in_frame[:, 0]))
            radius = sweep.circle.radius
            target = np.array([radius * np.cos(angle), radius * np.sin(angle), height])
            target -= sum((pose[p - 1] * z_F[p] for p in between), np.zeros(3))
            z_last = z_F[n] if types[-1] == PRISMATIC else np.array([0.0, 0.0, 1.0])
            offset_z = target[2] / z_last[2]
            crossing = target - offset_z * z_last
            model = model.with_parameters(**{f"d{n}": float(offset_z)})
        dtheta = float(np.arctan2(crossing[1], crossing[0]))
        model = model.with_parameters(
            **{f"a{joint}": float(np.hypot(crossing[0], crossing[1])), f"dtheta{joint}": dtheta}
        )
        model = _directions(model, joint, dtheta, z_F)
    return CpaResult(absorb_dtheta1(model), sweeps)
