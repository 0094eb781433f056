"""Outliers found from the adjustment itself: each point's residual against the noise the fit estimates
without it (data snooping), the largest set aside first, then the fit again."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import fdtri

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.adjustment import Adjustment, adjust, vector_free
from scara_cpa_ros.identification.cpa import cpa

FALSE_ALARM = 1e-4
"""The chance that a campaign of clean points has one set aside (Bonferroni over its points)."""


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
    test's figures do not depend on how the base frame's turn is parametrised, so its Jacobian serves.
    """
    fit = fit or adjust(cpa(points).model, points, vector_free(points.joint_types))
    residuals, jacobian = fit.residuals, fit.jacobian
    assert residuals is not None and jacobian is not None  # adjust() keeps both
    n = len(points)
    dof = 3 * n - jacobian.shape[1]
    if dof <= 3:
        return None
    r = residuals.reshape(n, 3)
    J = jacobian.reshape(n, 3, -1)
    normal_inverse = np.linalg.pinv(jacobian.T @ jacobian)
    Q = np.eye(3) - np.einsum("nik,njk->nij", J @ normal_inverse, J)
    try:
        quadratic = np.einsum("ni,ni->n", r, np.linalg.solve(Q, r[:, :, None])[:, :, 0])
    except np.linalg.LinAlgError:  # a point the fit passes through exactly (leverage 1): no test of its own
        quadratic = np.einsum("ni,nij,nj->n", r, np.linalg.pinv(Q, hermitian=True), r)
    sse_without = np.maximum(residuals @ residuals - quadratic, 1e-300)
    statistic = (quadratic / 3) / (sse_without / (dof - 3))
    worst = int(np.argmax(statistic))
    critical = float(fdtri(3, dof - 3, 1 - FALSE_ALARM / n))  # the F(3, dof - 3) quantile
    if statistic[worst] <= critical:
        return None
    # The test runs on the residuals as fitted (weighted ones: each reading's own noise); its size is in metres.
    metres = (residuals if fit.residuals_m is None else fit.residuals_m).reshape(n, 3)
    return Outlier(worst, float(np.linalg.norm(metres[worst])), float(np.sqrt(statistic[worst])),
                   float(np.sqrt(critical)))  # fmt: skip
