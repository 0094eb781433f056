"""Inverse kinematics with an identified vector model: the joint values that compensate its defects."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.errors import ModelError
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE, VectorModel

_FD_STEP = 1e-7
_MAX_ITERATIONS = 30
_TOLERANCE_M = 1e-10


@dataclass(frozen=True)
class InverseKinematicsResult:
    q: np.ndarray
    """(N, n_joints) joint values, SI."""
    error_m: np.ndarray
    """(N,) distance between the requested point and the model's target at q."""
    converged: np.ndarray
    """(N,) whether Gauss-Newton converged for that point."""


def planar_links(model: VectorModel, q_fixed: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Link 1's length, and per pose link 2's length and phase as the model sees it: from axis 2 to
    the target, joints 1 and 2 at zero, the others at q_fixed (a tool off the roll axis changes it)."""
    q = q_fixed.copy()
    q[:, 0] = 0.0
    q[:, 1] = 0.0
    frames = model.frames(q)
    link2 = frames.p_base_target - frames.p_base_joint[1]
    return model.parameters["a1"], np.hypot(link2[:, 0], link2[:, 1]), np.arctan2(link2[:, 1], link2[:, 0])


def planar_solution(model: VectorModel, p_base: np.ndarray, q_fixed: np.ndarray, elbow: int) -> np.ndarray:
    """The two-link solution for q1, q2 in the base plane, with the model's own link lengths: exact for a
    robot whose axes are parallel, the seed of inverse_kinematics otherwise; the other joints at q_fixed,
    (N, n) per point or (1, n) for all of them."""
    L1, L2, phase2 = planar_links(model, q_fixed)
    q = np.broadcast_to(q_fixed, (len(p_base), q_fixed.shape[1])).copy()
    r2 = p_base[:, 0] ** 2 + p_base[:, 1] ** 2
    cos_q2 = np.clip((r2 - L1**2 - L2**2) / (2 * L1 * L2), -1.0, 1.0)
    q2 = elbow * np.arccos(cos_q2)
    q1 = np.arctan2(p_base[:, 1], p_base[:, 0]) - np.arctan2(L2 * np.sin(q2), L1 + L2 * np.cos(q2))
    q[:, 0] = q1
    q[:, 1] = q2 - phase2
    return q


def reach_problems(
    model: VectorModel, p_tracker: np.ndarray, q_fixed: np.ndarray, margin_m: float = 1e-6
) -> dict[int, str]:
    """Targets the arm cannot reach, or only at a singularity, by index: farther from axis 1 than the
    two links stretched, nearer than them folded, or on axis 1 itself (where q1 is undetermined).
    q_fixed gives the joints not solved for, as to inverse_kinematics."""
    p_base = model.T_tracker_base.inv().apply(np.atleast_2d(p_tracker))
    L1, L2, _ = planar_links(model, np.array(np.atleast_2d(q_fixed), dtype=float))
    r = np.hypot(p_base[:, 0], p_base[:, 1])
    problems = {}
    for i in np.flatnonzero(r < margin_m):
        problems[int(i)] = "on axis 1 (a singularity: q1 is undetermined)"
    for i in np.flatnonzero(r > L1 + L2 - margin_m):
        problems[int(i)] = f"{r[i] * 1e3:.3f} mm from axis 1, the arm reaches {(L1 + L2[i]) * 1e3:.3f} mm at most"
    for i in np.flatnonzero((r < abs(L1 - L2) + margin_m) & (r >= margin_m)):
        problems[int(i)] = (
            f"{r[i] * 1e3:.3f} mm from axis 1, the arm folded comes no nearer than {abs(L1 - L2[i]) * 1e3:.3f} mm"
        )
    return problems


def inverse_kinematics(
    model: VectorModel,
    p_tracker: np.ndarray,
    q_fixed: np.ndarray | None = None,
    elbow: int = -1,
) -> InverseKinematicsResult:
    """Joint values that put the model's target on each requested point (tracker frame, m).

    Joints 1 and 2 place the target in the plane; a prismatic joint 3 (a 4-axis SCARA's quill)
    its height. Later joints (the tool roll) are not solved for: their values come from q_fixed
    (default zero). On a 2R arm the height is not reachable, so the solution is the point of its
    workspace nearest the request. elbow is the sign of q2 of the branch wanted.
    """
    if model.n_joints < 2:
        raise ModelError("inverse kinematics needs at least two joints")
    p_tracker = np.atleast_2d(np.asarray(p_tracker, dtype=float))
    n = model.n_joints
    q = np.zeros((p_tracker.shape[0], n)) if q_fixed is None else np.array(np.atleast_2d(q_fixed), dtype=float)
    if q.shape != (p_tracker.shape[0], n):
        raise ModelError(f"q_fixed must have shape ({p_tracker.shape[0]}, {n})")
    solved = [0, 1] + ([2] if n > 2 and model.joint_types[2] == PRISMATIC else [])
    p_base = model.T_tracker_base.inv().apply(p_tracker)
    q = planar_solution(model, p_base, q, elbow)
    converged = np.zeros(p_tracker.shape[0], dtype=bool)
    for _ in range(_MAX_ITERATIONS):
        residual = model.target_in_base(q) - p_base
        jac = np.empty((q.shape[0], 3, len(solved)))
        for col, j in enumerate(solved):
            q_step = q.copy()
            q_step[:, j] += _FD_STEP
            jac[:, :, col] = (model.target_in_base(q_step) - p_base - residual) / _FD_STEP
        normal = np.einsum("nij,nik->njk", jac, jac)
        rhs = np.einsum("nij,ni->nj", jac, residual)
        step = np.linalg.solve(normal, rhs[..., None])[..., 0]
        q[:, solved] -= step
        converged = np.max(np.abs(step), axis=1) < _TOLERANCE_M
        if converged.all():
            break
    # Each revolute angle in (-pi, pi]: the same pose, not one hundreds of turns away.
    revolute = [j for j, kind in enumerate(model.joint_types) if kind == REVOLUTE]
    q[:, revolute] = np.angle(np.exp(1j * q[:, revolute]))
    error = np.linalg.norm(model.target_in_base(q) - p_base, axis=1)
    return InverseKinematicsResult(q, error, converged)
