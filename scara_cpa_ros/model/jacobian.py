"""The analytic Jacobian of the vector model's chain: how the target moves with each parameter, for N poses at once."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from scara_cpa_ros.model.vector_model import REVOLUTE, ChainFrames, VectorModel, axis_frame


def _axis_frame_derivatives(I: float, J: float) -> tuple[np.ndarray, np.ndarray]:
    """d/dI and d/dJ of vector_model.axis_frame(I, J) (paper eq. 8), with K = sqrt(1 - I^2 - J^2), s = sqrt(1 - I^2)."""
    K = np.sqrt(1.0 - I * I - J * J)
    s = np.sqrt(1.0 - I * I)
    d_dI = np.array(
        [
            [-I / s, 0.0, 1.0],
            [-J / s**3, -I * J * J / (K * s**3), 0.0],
            [-K / s + I * I / (K * s) - I * I * K / s**3, -I * J / s**3, -I / K],
        ]
    )
    d_dJ = np.array(
        [
            [0.0, 0.0, 0.0],
            [-I / s, -J / (K * s), 1.0],
            [I * J / (K * s), -1.0 / s, -J / K],
        ]
    )
    return d_dI, d_dJ


def target_columns(
    model: VectorModel, q: np.ndarray, chain: ChainFrames | None = None, turns: np.ndarray | None = None
) -> Iterator[tuple[str, np.ndarray]]:
    """Parameter by parameter (one at a time: at 10^6 poses each is 24 MB), its name and the (N, 3)
    derivative of model.target_in_base(q): a turn (dtheta_k) moves the target
    about axis k through O_k, a length (a_k, d_n) along its own direction, an axis direction (I_k, J_k)
    turns everything after O_k. `chain`: model.frames(q), and `turns`: joint_columns(model, q, chain), when they
    are at hand."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    P = model.parameters
    chain = chain or model.frames(q)
    p = chain.p_base_target
    turns = joint_columns(model, q, chain) if turns is None else turns
    for k, kind in enumerate(model.joint_types, start=1):
        R_k, O_k = chain.R_base_joint[k - 1], chain.p_base_joint[k - 1]
        if k > 1:
            # R_k = M A_k, M the frame before joint k's axis, turns all after O_k: dp = R_k A_k' dA R_k' (p - O_k).
            A = axis_frame(P[f"I{k}"], P[f"J{k}"])
            w = np.einsum("nji,nj->ni", R_k, p - O_k)
            turned = np.stack([w @ (A.T @ dA).T for dA in _axis_frame_derivatives(P[f"I{k}"], P[f"J{k}"])], axis=2)
            columns = np.einsum("nij,njk->nik", R_k, turned, optimize=True)
            yield f"I{k}", columns[:, :, 0]
            yield f"J{k}", columns[:, :, 1]
        if kind == REVOLUTE:
            yield f"dtheta{k}", turns[:, :, k - 1]
            yield f"a{k}", chain.x_base_link[k - 1]
    yield f"d{model.n_joints}", chain.R_base_joint[-1][:, :, 2]
    for joint, part, order, _ in model.transmission:
        # A coefficient turns the joint by its harmonic of the encoder's angle: as dtheta does, scaled.
        wave = chain.waves[joint][:, order - 1]
        yield f"te{joint}{part}{order}", (wave.real if part == "c" else wave.imag)[:, None] * turns[:, :, joint - 1]


def joint_columns(model: VectorModel, q: np.ndarray, chain: ChainFrames | None = None) -> np.ndarray:
    """(N, 3, n) derivative of model.target_in_base(q) with respect to each joint's value: a revolute
    joint turns the target about its axis through O_k (as dtheta_k does), a prismatic one moves it along
    its direction."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    chain = chain or model.frames(q)
    p = chain.p_base_target
    columns = np.empty((len(q), 3, model.n_joints))
    for k, kind in enumerate(model.joint_types, start=1):
        R_k, O_k = chain.R_base_joint[k - 1], chain.p_base_joint[k - 1]
        columns[:, :, k - 1] = _cross(R_k[:, :, 2], p - O_k) if kind == REVOLUTE else R_k[:, :, 2]
    return columns


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of (N, 3) vectors, written out: twice numpy.cross's speed on the chain's arrays."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def rotvec_jacobian(rotvec: np.ndarray) -> np.ndarray:
    """(3, 3) right Jacobian J_r of the rotation vector: R(phi + d) ~ R(phi) exp(J_r(phi) d)."""
    theta = float(np.linalg.norm(rotvec))
    skew = np.array([[0.0, -rotvec[2], rotvec[1]], [rotvec[2], 0.0, -rotvec[0]], [-rotvec[1], rotvec[0], 0.0]])
    if theta < 1e-8:
        return np.eye(3) - skew / 2
    return np.asarray(
        np.eye(3) - (1 - np.cos(theta)) / theta**2 * skew + (theta - np.sin(theta)) / theta**3 * skew @ skew
    )


def rotated_point_columns(rotvec: np.ndarray, p: np.ndarray) -> Iterator[np.ndarray]:
    """The (N, 3) derivative of Rotation.from_rotvec(rotvec).apply(p) with respect to each component j of
    rotvec, one at a time (at 10^6 points each is 24 MB), for points p (N, 3): -R [p]x J_r, whose column j
    is R (J_r e_j x p)."""
    from scipy.spatial.transform import Rotation  # as vector_model.rotation_z's

    R = Rotation.from_rotvec(rotvec).as_matrix()
    J_r = rotvec_jacobian(rotvec)
    for j in range(3):
        yield np.cross(J_r[:, j], p) @ R.T
