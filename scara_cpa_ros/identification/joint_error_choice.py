"""Which joint errors the data support: the order of the transmission error (with the lost motion, from sweeps
at two speeds) chosen by cross-validation over blocks of each sweep's range."""

from __future__ import annotations

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.adjustment import Adjustment
from scara_cpa_ros.identification.cpa import cpa
from scara_cpa_ros.identification.identify import check_identified, swept_at_two_speeds, vector_adjustment
from scara_cpa_ros.identification.tracker_residuals import TrackerResiduals

FOLDS = 4
"""Each sweep's range is cut into FOLDS * BLOCKS_PER_FOLD blocks; fold f holds every FOLDS-th block."""
BLOCKS_PER_FOLD = 4
GAIN = 0.02
"""An order is kept when it lowers the held-out residuals' mean square by this fraction at least."""


def _folds(points: PointSet) -> np.ndarray:
    """(N,) each point's fold: its block along its own sweep's joint, every FOLDS-th block one fold."""
    fold = np.zeros(len(points), dtype=int)
    blocks = FOLDS * BLOCKS_PER_FOLD
    for joint in np.unique(points.sweep):
        rows = points.sweep == joint
        q = points.q[rows, joint - 1]
        span = float(np.ptp(q)) or 1.0
        fold[rows] = np.minimum((q - q.min()) / span * blocks, blocks - 1).astype(int) % FOLDS
    return fold


def _fold_fit(train: PointSet, order: int, lost_motion: bool) -> Adjustment:
    """The vector model fitted to a fold's training points, refused as identify refuses it (a ScaraCpaError); its
    solution alone is used, so neither its shared errors' covariance nor its lack of fit is made, nor its take-up
    travel fitted (a reversal test's stops lie in one block: they change no order's held-out error)."""
    fit = vector_adjustment(cpa(train), train, order, lost_motion, shared_errors=False, take_up=False)
    check_identified("vector", fit.time_offset_s, fit.model)
    return fit


def held_out_error(points: PointSet, order: int, lost_motion: bool) -> float | None:
    """The mean square of the residuals (m^2) at each fold's points of the fit to the others' (None: a fold's
    fit is refused, lost motion at one speed among the reasons)."""
    fold = _folds(points)
    total, count = 0.0, 0
    for f in range(FOLDS):
        train, test = points.select(fold != f), points.select(fold == f)
        try:
            fit = _fold_fit(train, order, lost_motion)
        except ScaraCpaError:
            return None
        at = test.at_time_offset(fit.time_offset_s or 0.0)
        residuals = TrackerResiduals.of_points(fit.model, [], at).residuals(np.zeros(0))
        total += float(np.sum(residuals**2))
        count += residuals.size
    return total / count


def supported_order(points: PointSet, highest: int) -> tuple[int, bool]:
    """The least order K (0 to `highest`) after which one more lowers the held-out error by less than GAIN, and
    whether the lost motion is fitted with it: for continuous points of which some joint is swept at two
    speeds (at one, it would hide in the clock offset: identify refuses it, so it is left out here)."""
    lost_motion = points.dq is not None and swept_at_two_speeds(points)
    best = held_out_error(points, 0, lost_motion)
    if best is None:
        return 0, lost_motion
    for order in range(1, highest + 1):
        error = held_out_error(points, order, lost_motion)
        if error is None or error > (1 - GAIN) * best:
            return order - 1, lost_motion
        best = error
    return highest, lost_motion
