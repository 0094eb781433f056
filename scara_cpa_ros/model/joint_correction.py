"""Joint correction: the joint values with which the identified robot does what the nominal one would."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.errors import ModelError
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE, VectorModel, turned_about_z

_FD_STEP = 1e-7
_MAX_ITERATIONS = 30
_TOLERANCE = 1e-11
"""m or rad: a correction step this small has converged."""
_SINGULAR_CONDITION = 1e6
"""Condition number of the task Jacobian beyond which a pose counts as singular (the arm stretched)."""


def task_names(joint_types: tuple[str, ...]) -> tuple[str, ...]:
    """What the joints control, in the base frame: x, y; z with a quill (a prismatic joint); the tool's
    turn about z with a tool roll (a revolute joint after the first two)."""
    names = ["x", "y"]
    if PRISMATIC in joint_types[2:]:
        names.append("z")
    if REVOLUTE in joint_types[2:]:
        names.append("turn")
    if len(names) != len(joint_types):
        raise ModelError(f"{len(joint_types)} joints do not control {', '.join(names)} one to one: "
                         "joint correction takes RR, RRP, RRR or RRPR robots")  # fmt: skip
    return tuple(names)


def task(model: VectorModel, q: np.ndarray) -> np.ndarray:
    """(N, m) what the joints control (task_names), base frame: m, and rad for the tool's turn."""
    frames = model.frames(q)
    names = task_names(model.joint_types)
    out = [frames.p_base_target[:, 0], frames.p_base_target[:, 1]]
    if "z" in names:
        out.append(frames.p_base_target[:, 2])
    if "turn" in names:
        k = model.n_joints - 1 - model.joint_types[::-1].index(REVOLUTE)
        R = turned_about_z(frames.R_base_joint[k], q[:, k] + model.parameters[f"dtheta{k + 1}"])
        out.append(np.arctan2(R[:, 1, 0], R[:, 0, 0]))
    return np.stack(out, axis=1)


def _difference(a: np.ndarray, b: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    d = np.asarray(a - b)
    if "turn" in names:
        d[:, -1] = np.angle(np.exp(1j * d[:, -1]))  # a turn differs by less than half a turn
    return d


def task_jacobian(model: VectorModel, q: np.ndarray) -> np.ndarray:
    """(N, m, n) derivative of the task with respect to the joints (forward differences, every stepped pose
    in one evaluation of the chain)."""
    names = task_names(model.joint_types)
    n = model.n_joints
    steps = np.concatenate([np.zeros((1, n)), _FD_STEP * np.eye(n)])
    values = task(model, (q[None, :, :] + steps[:, None, :]).reshape(-1, n)).reshape(n + 1, len(q), -1)
    columns = [_difference(values[j + 1], values[0], names) / _FD_STEP for j in range(n)]
    return np.stack(columns, axis=2)


@dataclass(frozen=True)
class JointCorrection:
    q: np.ndarray
    """(N, n) corrected joint values, SI."""
    error: np.ndarray
    """(N, m) task left after correction (identified minus nominal): m, rad for the turn."""
    height_m: np.ndarray
    """(N,) height of the identified robot's target minus the nominal one's (the 2R arm cannot change it)."""
    converged: np.ndarray
    """(N,) whether the correction converged."""
    singular: np.ndarray
    """(N,) whether the pose is at a singularity of the identified robot (not corrected)."""


def height_offset(identified: VectorModel, nominal: VectorModel) -> float:
    """What to add to the identified robot's heights to compare them with the nominal one's, m.

    The height of the base origin is a convention (CPA puts it in joint 1's circle; it trades with
    the target's offset d_n): heights compare once the two offsets d_n agree.
    """
    d = f"d{identified.n_joints}"
    return nominal.parameters[d] - identified.parameters[d]


def correct_joints(identified: VectorModel, nominal: VectorModel, q_nominal: np.ndarray) -> JointCorrection:
    """The joint values with which `identified` does, in its base frame, what `nominal` does at
    q_nominal; a pose where the identified robot is singular (its task Jacobian nearly rank-deficient)
    is not corrected (`singular`)."""
    if identified.joint_types != nominal.joint_types:
        raise ModelError("the identified and the nominal robot must have the same joints")
    names = task_names(identified.joint_types)
    q_nominal = np.atleast_2d(np.asarray(q_nominal, dtype=float))
    offset = height_offset(identified, nominal)
    goal = task(nominal, q_nominal)
    if "z" in names:
        goal[:, names.index("z")] -= offset
    q = q_nominal.copy()
    jacobian = task_jacobian(identified, q)
    singular = np.linalg.cond(jacobian) > _SINGULAR_CONDITION
    active = ~singular
    jacobian = jacobian[active]  # the first step's, at the nominal joint values
    converged = np.zeros(len(q), dtype=bool)
    for _ in range(_MAX_ITERATIONS):
        residual = _difference(task(identified, q[active]), goal[active], names)
        step = np.linalg.solve(jacobian, residual[..., None])[..., 0]
        q[active] -= step
        converged[active] = np.max(np.abs(step), axis=1) < _TOLERANCE
        if converged[active].all():
            break
        jacobian = task_jacobian(identified, q[active])
    error = _difference(task(identified, q), goal, names)
    height = identified.target_in_base(q)[:, 2] + offset - nominal.target_in_base(q_nominal)[:, 2]
    return JointCorrection(q, error, height, converged & ~singular, singular)


def velocity_map(identified: VectorModel, nominal: VectorModel, q_nominal: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(N, n, n) M with dq = M dq_nominal: the joint speeds with which the identified robot moves its task
    as the nominal one does (J_identified(q)^-1 J_nominal(q_nominal)); accelerations map the same way to
    first order (the change of M along the move is neglected)."""
    return np.linalg.solve(task_jacobian(identified, q), task_jacobian(nominal, q_nominal))
