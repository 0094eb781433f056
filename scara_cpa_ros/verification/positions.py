"""ISO 9283's test positions P1-P5 for a robot description: in the largest cube (a square, for an arm
that cannot change its height) its joints reach within their limits, edges parallel to the base frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.errors import RobotFileError
from scara_cpa_ros.model.inverse_kinematics import planar_links, planar_solution
from scara_cpa_ros.model.vector_model import PRISMATIC, VectorModel
from scara_cpa_ros.robot.description import RobotDescription

NAMES = ("P1", "P2", "P3", "P4", "P5")
INSET = 0.1
"""P2-P5 lie on the test plane's diagonals, this fraction of a diagonal in from each corner (ISO 9283)."""
_EDGE_SAMPLES = 12


@dataclass(frozen=True)
class PoseTestPositions:
    """The commanded positions of an ISO 9283 pose test, and the nominal joint values that reach them."""

    p_base: np.ndarray
    """(5, 3) positions in the base frame scara_base, m: P1 the cube's centre, P2-P5 on its test plane."""
    q: np.ndarray
    """(5, n) joint values with the nominal geometry, SI."""
    half_size_m: float
    """Half the edge of the cube (square) they were laid out in."""

    names: tuple[str, ...] = NAMES


def planar_landing(model: VectorModel, q: np.ndarray, q_fixed: np.ndarray) -> np.ndarray:
    """(N, 2) where the arm's target lands in the base plane for joint values q (joints 1, 2 varying, the
    others at q_fixed), from its two planar links: no chain evaluated per point."""
    L1, L2, phase2 = planar_links(model, q_fixed[None])
    angle2 = q[:, 0] + q[:, 1] + phase2
    return np.column_stack([L1 * np.cos(q[:, 0]) + L2 * np.cos(angle2), L1 * np.sin(q[:, 0]) + L2 * np.sin(angle2)])


def _reachable(
    robot: RobotDescription, model: VectorModel, p_base: np.ndarray, q_fixed: np.ndarray, elbow: int
) -> np.ndarray:
    """(...,) whether the nominal arm (`model`, of `robot`) reaches each xy point within its joint limits (one
    elbow branch)."""
    flat = p_base.reshape(-1, 3)
    q = planar_solution(model, flat, q_fixed[None], elbow)
    # The solution clips out-of-reach points to the arm stretched or folded: those do not land on them.
    landed = planar_landing(model, q, q_fixed)
    exact = np.linalg.norm(landed - flat[:, :2], axis=1) < 1e-9
    return np.asarray(exact & ~robot.outside_limits(q).any(axis=1)).reshape(p_base.shape[:-1])


def iso_positions(robot: RobotDescription, elbow: int = -1) -> PoseTestPositions:
    """P1-P5: the square of the arm's plane (x, y) of largest side whose edges its joints reach, P1 at
    its centre; with a quill, a cube whose height is the quill's travel at most, and P2-P5 on its
    diagonal plane through the base frame's z. Other joints (a tool roll) at 0 or their nearest limit."""
    n = len(robot.joints)
    q_fixed = np.clip(np.zeros(n), robot.lower, robot.upper)
    quill = [k for k, j in enumerate(robot.joints) if j.type == PRISMATIC]
    if quill:
        q_fixed[quill[0]] = (robot.lower[quill[0]] + robot.upper[quill[0]]) / 2
    z = robot.nominal_model().target_in_base(q_fixed[None])[0, 2]
    nominal = robot.nominal_model().parameters
    reach = nominal["a1"] + abs(nominal["a2"]) + abs(nominal.get("a4", 0.0))
    # Candidate centres over the sector joint 1 sweeps, candidate half-sizes up to half the reach.
    r = np.linspace(0.1, 1.0, 19) * reach
    phi = np.linspace(robot.lower[0], robot.upper[0], 37)
    h = np.linspace(0.0, reach / 2, 121)[1:]
    centres = np.stack(np.meshgrid(r, phi, indexing="ij"), axis=-1).reshape(-1, 2)
    xy = np.column_stack([centres[:, 0] * np.cos(centres[:, 1]), centres[:, 0] * np.sin(centres[:, 1])])
    s = np.linspace(-1.0, 1.0, _EDGE_SAMPLES)
    square = np.concatenate([np.column_stack([s, np.full_like(s, e)]) for e in (-1.0, 1.0)]
                            + [np.column_stack([np.full_like(s, e), s]) for e in (-1.0, 1.0)])  # fmt: skip
    # The largest half-size at which a centre's whole square, and every smaller one, fits: grown one size
    # at a time for the centres whose squares have all fitted so far.
    largest = np.zeros(len(xy), dtype=int)
    model = robot.nominal_model()
    growing = _reachable(robot, model, np.column_stack([xy, np.full(len(xy), z)]), q_fixed, elbow)
    for size in h:
        if not growing.any():
            break
        boundary = xy[growing][:, None, :] + size * square[None, :, :]
        points = np.concatenate([boundary, np.full((*boundary.shape[:-1], 1), z)], axis=-1)
        fits = _reachable(robot, model, points, q_fixed, elbow).all(axis=1)
        largest[np.flatnonzero(growing)[fits]] += 1
        growing[np.flatnonzero(growing)[~fits]] = False
    best = int(np.argmax(largest))
    if largest[best] == 0:
        raise RobotFileError(f"robot {robot.name}: no square of its plane is within reach and the joint limits")
    half = float(h[largest[best] - 1])
    if quill:
        half = min(half, (robot.upper[quill[0]] - robot.lower[quill[0]]) / 2)
    centre = np.array([*xy[best], z])
    signs = [(-1, -1, -1), (1, 1, -1), (1, 1, 1), (-1, -1, 1)] if quill else [(-1, -1, 0), (1, -1, 0), (1, 1, 0),
                                                                               (-1, 1, 0)]  # fmt: skip
    corners = centre + half * np.array(signs, dtype=float)
    p_base = np.vstack([centre, centre + (1 - 2 * INSET) * (corners - centre)])
    q = np.tile(q_fixed, (5, 1))
    if quill:
        # The quill moves the target along z: its value follows from each position's height.
        q[:, quill[0]] = q_fixed[quill[0]] + (p_base[:, 2] - z)
    q = planar_solution(model, p_base, q, elbow)
    return PoseTestPositions(p_base, q, half)
