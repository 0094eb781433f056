"""The tracker's clock offset from a continuous campaign's sweeps: each sweep's phase against its joint's speed."""

from __future__ import annotations

import numpy as np
from scipy.linalg import block_diag

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import IdentifiabilityError
from scara_cpa_ros.identification.sweeps import RevoluteSweep, Sweep

MOVING = 1e-6
"""rad/s or m/s: a joint slower than this stood still at the reading."""
MAX_TIME_OFFSET_S = 10.0
"""Clocks of one cell that differ by more are not synchronised at all: no reading can be tied to a pose. The
one bound of the clock offset: identified, read from a calibration, simulated, or given to a campaign."""


def check_plausible_offset(offset_s: float, what: str) -> None:
    """Refuses, with an IdentifiabilityError, a clock offset beyond MAX_TIME_OFFSET_S that `what` gives."""
    if not abs(offset_s) <= MAX_TIME_OFFSET_S:
        raise IdentifiabilityError(
            f"{what} give a clock offset of {offset_s:.4g} s, more than clocks of one cell differ "
            f"({MAX_TIME_OFFSET_S:g} s): check the joint speeds' unit (dq<k>_deg_s, _rad_s, _mm_s, _m_s)"
        )


def moving_sweeps(points: PointSet) -> list[int]:
    """The sweeps whose joint moved at some reading (a continuous sweep), joint 1 first."""
    if points.dq is None:
        return []
    return [k for k in range(1, points.n_joints + 1) if np.any(np.abs(points.dq[points.sweep == k, k - 1]) > MOVING)]


def check_both_directions(points: PointSet) -> None:
    """Refuses, with an IdentifiabilityError, a continuous sweep measured with its joint moving one way only:
    a lag of the readings then shifts every point of the sweep alike, as the joint's zero offset does."""
    assert points.dq is not None
    for k in moving_sweeps(points):
        rows = points.sweep == k
        speeds = points.dq[rows, k - 1]
        moving = np.abs(speeds) > MOVING
        if np.ptp(points.q[rows][moving, k - 1]) == 0.0:
            raise IdentifiabilityError(
                f"sweep {k}: joint {k} is given a speed at its readings but its value never changes: the speeds "
                "contradict the joint values (a continuous sweep's joint moves; a stopped sweep has no speeds)"
            )
        if not (np.any(speeds > MOVING) and np.any(speeds < -MOVING)):
            raise IdentifiabilityError(
                f"sweep {k} moved joint {k} one way only: the clock offset cannot be told from joint {k}'s zero "
                f"offset (dtheta{k}, or the base frame's turn): measure the sweep both ways"
            )


def time_offset_estimate(sweeps: dict[int, Sweep]) -> float:
    """The time offset (s) that best explains every continuous sweep's phase: phase = c_k - dq_k offset,
    one c_k per sweep, one offset for all (linear least squares, along the path: m, m/s)."""
    targets, speeds = [], []
    for k, sweep in sorted(sweeps.items()):
        if sweep.points.dq is None or not np.any(sweep.points.dq[:, k - 1]):
            continue
        radius = sweep.circle.radius if isinstance(sweep, RevoluteSweep) else 1.0
        targets.append(sweep.phase * radius)
        speeds.append(sweep.points.dq[:, k - 1] * radius)
    if not targets:
        return 0.0
    # One intercept column per sweep (its rows only), then the offset's column, -speed.
    intercepts = [np.full((len(speed), 1), 1.0) for speed in speeds]
    design = np.column_stack([block_diag(*intercepts), -np.concatenate(speeds)])
    solution = np.linalg.lstsq(design, np.concatenate(targets), rcond=None)[0]
    return float(solution[-1])
