"""A reversal test's stops: which joints they test, and a first estimate of each one's lost motion and take-up."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.model.jacobian import joint_columns
from scara_cpa_ros.model.vector_model import REVOLUTE, TAKE_UP_START_RAD, VectorModel

REVERSAL_TEST_RAD = 1e-2
"""A stop at a known travel since a reversal below this (3 times a harmonic drive's longest take-up, 3 mrad)
is part of a reversal test: its lost motion still on its way from one side to the other."""
REVERSAL_TEST_STOPS = 6
"""The stops of a reversal test of a joint from which the identification fits its take-up travel."""
LOST_MOTION_START_RAD = 3e-5
"""Where a first estimate starts a joint's lost motion: a harmonic drive's (sim.joint_errors)."""
BLOCK_RAD = 0.0175
"""A reversal test's stops of one pose lie within this of each other (1 deg, the leg before each reversal)."""


def reversal_test_joints(joint_types: tuple[str, ...], approach: np.ndarray, travel: np.ndarray) -> tuple[int, ...]:
    """The revolute joints of which stops of these sides and travels since a reversal (N, n) hold a reversal test:
    REVERSAL_TEST_STOPS or more of a known side at a known travel below REVERSAL_TEST_RAD (robot.approach)."""
    short = (approach != 0) & (travel < REVERSAL_TEST_RAD)
    return tuple(k for k, kind in enumerate(joint_types, start=1)
                 if kind == REVOLUTE and int(short[:, k - 1].sum()) >= REVERSAL_TEST_STOPS)  # fmt: skip


def reversal_tested(points: PointSet) -> tuple[int, ...]:
    """The revolute joints of which the points hold a reversal test (reversal_test_joints)."""
    if points.travel is None or points.approach is None:
        return ()
    return reversal_test_joints(points.joint_types, points.approach, points.travel)


@dataclass(frozen=True)
class TakeUpEstimate:
    """A joint's lost motion and take-up travel from its reversal test's stops alone, rad."""

    lost_motion: float
    take_up: float
    take_up_std: float


def estimate_take_up(model: VectorModel, points: PointSet, joint: int) -> TakeUpEstimate | None:
    """Joint `joint`'s lost motion and take-up travel from the stops of its reversal test alone (each of a known
    side and travel since a reversal), their angular residuals at `model` fitted with an offset for each pose
    (what the geometry and the transmission error leave there: within the 0.7 deg of a test, a constant): a
    start for the whole fit, whose passes over every reading it saves (10^6 readings of the shipped plan took
    15.8 s so, 23.7 s from the construction and a fit again without joint 2's). None where the stops cannot give
    one (fewer than a reversal test, or no fit)."""
    from scipy.optimize import least_squares  # as adjustment's: imported where it fits

    assert points.approach is not None and points.travel is not None  # reversal_tested said so
    k = joint - 1
    rows = np.flatnonzero((points.approach[:, k] != 0) & np.isfinite(points.travel[:, k]))
    if len(rows) < REVERSAL_TEST_STOPS:
        return None
    q, side, s = points.q[rows], points.approach[rows, k], points.travel[rows, k]
    columns = joint_columns(model, q)[:, :, k]
    off = model.T_tracker_base.inv().apply(points.p_tracker[rows]) - model.target_in_base(q)
    angle = np.einsum("ij,ij->i", columns, off) / np.einsum("ij,ij->i", columns, columns)
    # A pose: the other joints where they were, its stops each within BLOCK_RAD of the next.
    held = np.round(np.delete(q, k, axis=1), 6)
    order = np.lexsort((q[:, k], *held.T))
    starts = np.any(np.diff(held[order], axis=0) != 0, axis=1) | (np.diff(q[order, k]) > BLOCK_RAD)
    block = np.empty(len(rows), dtype=int)
    block[order] = np.concatenate([[0], np.cumsum(starts)])
    blocks = int(block.max()) + 1
    if len(rows) <= blocks + 2:
        return None

    def misfit(x: np.ndarray) -> np.ndarray:
        lost, w = x[0], abs(x[1])
        return np.asarray(x[2:][block] + side * lost * (1 - 2 * np.exp(-s / w)) - angle)

    x0 = np.concatenate([[LOST_MOTION_START_RAD, TAKE_UP_START_RAD], np.zeros(blocks)])
    fit = least_squares(misfit, x0, method="lm", x_scale=np.concatenate([[1e-5, 1e-3], np.full(blocks, 1e-5)]))
    jac = fit.jac
    dof = len(rows) - len(x0)
    try:
        covariance = np.linalg.inv(jac.T @ jac) * float(fit.fun @ fit.fun) / dof
    except np.linalg.LinAlgError:
        return None
    std = float(np.sqrt(max(covariance[1, 1], 0.0)))
    return TakeUpEstimate(float(fit.x[0]), abs(float(fit.x[1])), std) if np.isfinite(std) else None
