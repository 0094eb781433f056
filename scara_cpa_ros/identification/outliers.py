"""Outliers found from the adjustment itself: each point's residual against the noise the fit estimates
without it (data snooping) and against its neighbours' along its sweep, the largest set aside first, then the
fit again."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import chdtri, fdtri

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.adjustment import Adjustment, adjust, vector_free
from scara_cpa_ros.identification.cpa import cpa

FALSE_ALARM = 1e-4
"""The chance that a campaign of clean points has one set aside (Bonferroni over its points)."""
NEIGHBOURS = 10
"""A streamed reading's neighbours along its sweep, half before and half after it. The structure a model leaves
(a joint's error beyond geometry, a lost motion taken up over a fraction of a degree) is smooth along the sweep
and they share it; a bad reading is its own."""
STOP_NEIGHBOURS = 4
"""A stop's neighbours in its sweep, in the order of the swept joint's value: two each side, 10 deg at the paper's
5-deg steps, over which a harmonic drive's error of orders 1-3 is close to a straight line."""
_CHI2_3_MEDIAN = float(chdtri(3, 0.5))
"""The median of a chi-square of 3 degrees of freedom: a stop's squared difference over it estimates the noise."""


@dataclass(frozen=True)
class Outlier:
    index: int
    """In the PointSet tested."""
    residual_m: float
    """Its distance to the vector model fitted with it."""
    ratio: float
    """Its residual over the noise that the fit without it estimates (sqrt of the test's F)."""
    critical_ratio: float


def largest_outlier(points: PointSet, fit: Adjustment | None = None) -> Outlier | None:
    """The point whose residual the noise explains least, if the test rejects it; else None.

    Each point's residual vector r_i (3 coordinates) is tested with its cofactor Q_i = I - H_ii of
    the vector adjustment and the residual variance of the fit without it:
    F_i = (r_i' Q_i^-1 r_i / 3) / (SSE_(i) / (dof - 3)), an F(3, dof - 3) variate for a clean point.
    `fit`: the vector adjustment of these points, when it was already made (else it is made here). The

    A point must also stand out from its neighbours along its sweep (_against_neighbours): a model that does not
    fully describe the robot leaves residuals above the noise, at thousands of streamed readings and at a
    stopped campaign's peaks of a joint's error alike, and they are lack of fit (lack_of_fit says so), not bad
    points to set aside one by one.
    """
    fit = fit or adjust(cpa(points).model, points, vector_free(points.joint_types))
    residuals, problem, x, factor = fit.residuals, fit.problem, fit.x, fit.factor
    assert residuals is not None and problem is not None and x is not None and factor is not None  # adjust()'s
    n, free = len(points), len(factor.z)
    dof = 3 * n - free
    if dof <= 3:
        return None
    r = residuals.reshape(n, 3)
    normal_inverse = np.linalg.pinv(factor.normal)
    Q = np.empty((n, 3, 3))
    for chunk in problem.chunks():
        J = chunk.jacobian(x).reshape(-1, 3, free)
        Q[chunk.rows] = np.eye(3) - np.einsum("nik,njk->nij", J @ normal_inverse, J)
    try:
        quadratic = np.einsum("ni,ni->n", r, np.linalg.solve(Q, r[:, :, None])[:, :, 0])
    except np.linalg.LinAlgError:  # a point the fit passes through exactly (leverage 1): no test of its own
        quadratic = np.einsum("ni,nij,nj->n", r, np.linalg.pinv(Q, hermitian=True), r)
    sse_without = np.maximum(residuals @ residuals - quadratic, 1e-300)
    statistic = (quadratic / 3) / (sse_without / (dof - 3))
    statistic = np.minimum(statistic, _against_neighbours(points, r))
    worst = int(np.argmax(statistic))
    critical = float(fdtri(3, dof - 3, 1 - FALSE_ALARM / n))  # the F(3, dof - 3) quantile
    if statistic[worst] <= critical:
        return None
    # The test runs on the residuals as fitted (weighted ones: each reading's own noise); its size is in metres.
    metres = (residuals if fit.residuals_m is None else fit.residuals_m).reshape(n, 3)
    return Outlier(worst, float(np.linalg.norm(metres[worst])), float(np.sqrt(statistic[worst])),
                   float(np.sqrt(critical)))  # fmt: skip


def _against_neighbours(points: PointSet, r: np.ndarray) -> np.ndarray:
    """(N,) each point's residual less the median of its neighbours' in its sweep (a streamed reading's NEIGHBOURS
    in its run of readings, in time order; a stop's STOP_NEIGHBOURS in the order of the swept joint), over the
    noise of those differences: an F(3, many) variate for a clean point whatever smooth structure the model
    leaves; inf in a run too short to tell. The stream's noise is the mean square of its thousands of
    differences; a stop sweep's, of tens, from their median, which its one bad point does not inflate."""
    statistic = np.full(len(points), np.inf)
    moving = np.zeros(len(points), bool) if points.dq is None else np.any(points.dq != 0, axis=1)
    local = np.full(r.shape, np.nan)
    label = np.where(moving, points.sweep, 0)
    edges = np.flatnonzero(np.diff(label)) + 1
    for start, end in zip(np.r_[0, edges], np.r_[edges, len(points)], strict=True):
        if moving[start]:
            _difference(r, np.arange(start, end), NEIGHBOURS, local)
    stops = ~moving
    for sweep in np.unique(points.sweep[stops]):
        rows = np.flatnonzero(stops & (points.sweep == sweep))
        swept = int(np.argmax(np.ptp(points.q[rows], axis=0)))
        _difference(r, rows[np.argsort(points.q[rows, swept], kind="stable")], STOP_NEIGHBOURS, local)
    squares = np.sum(local**2, axis=1)
    streamed, stopped = moving & ~np.isnan(squares), stops & ~np.isnan(squares)
    if streamed.any():
        statistic[streamed] = (squares[streamed] / 3) / np.mean(squares[streamed] / 3)
    if stopped.any():
        statistic[stopped] = (squares[stopped] / 3) / max(np.median(squares[stopped]) / _CHI2_3_MEDIAN, 1e-300)
    return statistic


def _difference(r: np.ndarray, run: np.ndarray, k: int, local: np.ndarray) -> None:
    """local[run] = each residual of the ordered `run` less the median of its k neighbours in it (the window moves
    in at the ends); left NaN for a run of k points or fewer."""
    if len(run) <= k:
        return
    at = np.arange(len(run))
    first = np.clip(at - k // 2, 0, len(run) - k - 1)
    others = np.arange(k)
    neighbours = first[:, None] + others + (others >= (at - first)[:, None])  # the window less the point
    local[run] = r[run] - np.median(r[run[neighbours]], axis=1)
