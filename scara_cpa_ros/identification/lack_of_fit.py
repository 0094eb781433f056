"""Lack of fit: the structure a calibration leaves in its residuals against each swept joint's value, tested
against the readings' own noise at a stated false-alarm rate, and counted in the covariance until a model
of it is fitted."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import chdtri, fdtri

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.adjustment import Adjustment
from scara_cpa_ros.identification.chunked import ChunkedResiduals
from scara_cpa_ros.identification.shared_errors import first_row, held_joint_groups
from scara_cpa_ros.identification.tracker_residuals import TIME_OFFSET, TrackerResiduals
from scara_cpa_ros.identification.uncertainty import ParameterCovariance, position_std
from scara_cpa_ros.model.vector_model import (
    REVOLUTE,
    VectorModel,
    lost_motion_names,
    transmission_names,
    transmission_term,
)

FALSE_ALARM = 0.01
"""The chance that a joint the model fully describes is said to leave structure, per joint and fit."""
MAX_BINS = 24
"""Bins of the joint's range, per direction of travel, at most (the coarse test: smooth structure)."""
FINE_BIN_RAD = float(np.deg2rad(0.25))
"""A revolute joint's bins in the fine test, where its points allow: a quarter of the shortest period of a
harmonic drive's ripple (twice its wave generator's turn: 1.125 deg of output at a ratio of 160), which the
coarse bins average away. Each test then runs at half the false-alarm rate."""
MIN_PER_BIN = 4
"""Points a bin holds at least, on average: with fewer, the bins are fewer."""
DRIFT_DEGREE = 3
"""Each continuous sweep's drift in time order left out of the test: a cubic, as a held joint goes from one
rest error to the next over a sweep (sim.motion's smooth step is one)."""
LEAST_STRUCTURE_M = 1e-7
"""A structure smaller than this at the target is below any tracker's resolution: not said."""
_RIDGE = 1e-9
"""Added to the column-scaled normal matrix's diagonal before it is inverted: a combination the data do not
determine gets a variance beyond any value, and one they do is unchanged to 1e-9."""
COUNTED_POINTS = 100_000
"""The points a lack of fit's counting sums its normal matrix over, at most (a sweep's every k-th reading)."""
UNFITTED_ORDERS = 3
"""The harmonics of each revolute joint's transmission error that a structure found is counted as, where none is
fitted: a harmonic drive's are mostly of orders 1 to 3 a turn (sim.joint_errors)."""


@dataclass(frozen=True)
class LackOfFit:
    """What the residuals of one swept joint's points show against its value, beyond their noise."""

    joint: int
    structure: float
    """The RMS of the residuals' bin means beyond their noise, in the joint's unit (rad, m): the joint error
    the model leaves."""
    at_target_m: float
    """Its RMS at the target, m."""
    statistic: float
    """Sum over the directions of travel of their bins' (mean / its standard error)^2."""
    threshold: float
    """The sum of each direction's quantile at 1 - FALSE_ALARM for a joint the model describes (an F quantile
    times the bins where two or more sweeps reach them, else chi-square, one degree of freedom a bin)."""
    bins: int
    stated_u_m: float = 0.0
    """The RMS of the position uncertainty the calibration states at the joint's points, m: a structure
    within it (the held joints' rest errors, averaged into the geometry, leave one) is what the covariance
    counts already."""

    @property
    def found(self) -> bool:
        return self.statistic > self.threshold and self.at_target_m > max(self.stated_u_m, LEAST_STRUCTURE_M)

    def warning(self, joint_type: str, method: str, counted: bool, fitted: int = 0) -> str:
        """The line said: the joint, the size, and what to do; `counted`: whether the stds count it; `fitted`: the
        highest order of the joint's transmission error fitted (0: none)."""
        structure = f"{self.structure * 1e6:.1f} {'urad' if joint_type == REVOLUTE else 'um'}"
        stds = "its RMS is counted in the stds and u; " if counted else f"the {method} model states no uncertainty; "
        found = (
            f"the {method} model leaves structure in the residuals against joint {self.joint}'s value: {structure} "
            f"RMS ({self.at_target_m * 1e3:.4f} mm at the target; {self.statistic:.0f} against {self.threshold:.0f}"
            f" over {self.bins} bins, {FALSE_ALARM:.0%} false alarms): "
        )
        if fitted:
            return (
                f"{found}what its joint errors (transmission error to order {fitted}, lost motion) leave: a harmonic "
                f"drive's ripple or the lost motion's take-up after a reversal, which no term describes, or a higher "
                f"order (identify --joint-errors {fitted + 1} or more); {stds.removesuffix('; ')}"
            )
        return (
            f"{found}a joint error beyond geometry (transmission error, lost motion) or a model too simple; {stds}"
            "identify the joint errors (identify --joint-errors K, a higher K if given) from continuous sweeps both "
            "ways at two speeds (scara_cpa_ros/config/paper_joint_errors_plan.yaml)"
        )


def _along_joint(model: VectorModel, points: PointSet, joint: int) -> tuple[np.ndarray, np.ndarray]:
    """Each point's residual along its joint's motion, in the joint's unit (how far the joint would move the
    model's target towards the reading), and the target's motion per unit of the joint (m): as the adjustment
    has them, each joint's lost motion in its direction of travel."""
    problem = TrackerResiduals.of_points(model, [], points)
    x = np.zeros(0)
    column = problem.joint_columns(x)[:, :, joint - 1]  # tracker frame, as the residuals
    residual = -problem.residuals(x).reshape(-1, 3)
    norm = np.linalg.norm(column, axis=1)
    return np.einsum("ni,ni->n", residual, column) / norm**2, norm


def _runs(points: PointSet, joint: int) -> np.ndarray:
    """(N,) which continuous sweep of the joint each point belongs to (0, 1, ...; -1 for a stop)."""
    run = np.full(len(points), -1)
    for k, (rows, _) in enumerate(g for g in held_joint_groups(points) if points.sweep[first_row(g[0])] == joint):
        run[rows] = k
    return run


def _without_drift(along: np.ndarray, run: np.ndarray) -> np.ndarray:
    """The residuals less each continuous sweep's polynomial in time order (DRIFT_DEGREE): what the held
    joints' rest errors do over a sweep, which is no function of the swept joint's value (the covariance
    counts their mean and linear drift already: shared_errors.SharedErrors)."""
    out = along.copy()
    for k in np.unique(run[run >= 0]):
        index = np.flatnonzero(run == k)  # in time order: out, then back
        order = np.linspace(-0.5, 0.5, len(index))
        out[index] -= np.polyval(np.polyfit(order, along[index], DRIFT_DEGREE), order)
    return out


def _bin_counts(q: np.ndarray, joint_type: str) -> tuple[int, ...]:
    """The tests' bin counts of a joint's values: the coarse test's, MAX_BINS at most, and for a revolute joint
    the fine test's, FINE_BIN_RAD wide (where it differs); MIN_PER_BIN points a bin on average at least."""
    most = len(q) // MIN_PER_BIN
    coarse = max(1, min(MAX_BINS, most))
    fine = max(1, min(int(np.ptp(q) / FINE_BIN_RAD), most)) if joint_type == REVOLUTE else coarse
    return (coarse, fine) if fine > coarse else (coarse,)


def _bins(q: np.ndarray, count: int) -> np.ndarray:
    """Each value's bin of `count` over the range."""
    edges = np.linspace(q.min(), q.max(), count + 1)
    return np.clip(np.searchsorted(edges, q, side="right") - 1, 0, count - 1)


@dataclass(frozen=True)
class _Test:
    statistic: float
    """Of the bin means against their noise."""
    threshold: float
    bins: int
    excess: float
    """Sum over the bins of (mean^2 - its noise variance) times its points."""
    points: int


def _between_sweeps(value: np.ndarray, which: np.ndarray, run: np.ndarray, alarm: float) -> _Test | None:
    """Bin means of two or more sweeps against the spread of each sweep's own: what repeats from sweep to
    sweep is a function of the joint's value, what does not (noise, drift) is noise. F-test."""
    runs = np.unique(run)
    means = np.full((which.max() + 1, len(runs)), np.nan)
    for j, k in enumerate(runs):
        mine = run == k
        n = np.bincount(which[mine], minlength=means.shape[0])
        total = np.bincount(which[mine], weights=value[mine], minlength=means.shape[0])
        means[n > 0, j] = total[n > 0] / n[n > 0]
    full = ~np.isnan(means).any(axis=1)  # bins every sweep reaches
    means = means[full]
    if len(means) < 2:
        return None
    bins, sweeps = means.shape
    mean = means.mean(axis=1)
    spread = float(np.sum((means - mean[:, None]) ** 2) / (bins * (sweeps - 1)))  # one sweep's bin mean
    if spread <= 0:
        return None
    statistic = float(np.sum(sweeps * mean**2) / bins / spread)
    threshold = float(fdtri(bins, bins * (sweeps - 1), 1 - alarm))
    excess = float(np.sum(mean**2 - spread / sweeps)) * len(value) / bins
    return _Test(statistic * bins, threshold * bins, bins, excess, len(value))


def _against_neighbours(value: np.ndarray, q: np.ndarray, which: np.ndarray, alarm: float) -> _Test | None:
    """Bin means of one sweep (or of stops) against the noise that successive differences in the joint's order
    give, so that a structure smooth over a few points does not count as noise. Chi-square test."""
    order = np.argsort(q, kind="stable")
    noise = float(np.sum(np.diff(value[order]) ** 2) / (2 * (len(value) - 1)))
    n = np.bincount(which)
    mean = np.bincount(which, weights=value)[n > 0] / n[n > 0]
    n = n[n > 0]
    if len(n) < 2 or noise <= 0:
        return None
    statistic = float(np.sum(n * mean**2) / noise)
    return _Test(statistic, float(chdtri(len(n), alarm)), len(n), float(np.sum(n * mean**2 - noise)),
                 int(n.sum()))  # fmt: skip


def joint_lack_of_fit(model: VectorModel, points: PointSet, joint: int,
                      covariance: ParameterCovariance | None = None) -> LackOfFit | None:  # fmt: skip
    """The test of one joint's sweep points, each direction of travel apart (None: too few points): the sum
    of the directions' statistics against the sum of their thresholds, in coarse bins and, where the points
    allow, in fine ones (the one that finds the more structure is reported); and the position uncertainty that
    `covariance` states at them."""
    kept = points.select(points.sweep == joint)
    if len(kept) < 2 * MIN_PER_BIN:
        return None
    along, norm = _along_joint(model, kept, joint)
    run = _runs(kept, joint)
    along = _without_drift(along, run)
    direction = np.zeros(len(kept)) if kept.dq is None else np.sign(kept.dq[:, joint - 1])
    joint_type = kept.joint_types[joint - 1]
    resolutions: dict[int, list[_Test]] = {}
    for way in np.unique(direction):
        rows = direction == way
        q, value = kept.q[rows, joint - 1], along[rows]
        if len(value) < 2 * MIN_PER_BIN:
            continue
        several = len(np.unique(run[rows])) > 1 and (run[rows] >= 0).all()
        counts = _bin_counts(q, joint_type)
        for resolution, count in enumerate(counts):
            which, alarm = _bins(q, count), FALSE_ALARM / len(counts)
            test = (
                _between_sweeps(value, which, run[rows], alarm)
                if several
                else _against_neighbours(value, q, which, alarm)
            )
            if test is not None:
                resolutions.setdefault(resolution, []).append(test)
    if not resolutions:
        return None
    findings = [_summed(tests) for tests in resolutions.values()]
    statistic, threshold, bins, structure = max(findings, key=lambda f: (f[0] > f[1], f[3]))
    stated = 0.0
    if covariance is not None:
        # A few hundred points: enough. Each in its direction of travel, as the residuals have it: a fitted lost
        # motion's value is no uncertainty of theirs.
        every = slice(None, None, max(1, len(kept) // 200))
        directions = kept.directions
        u = position_std(
            model,
            covariance,
            kept.q[every],
            direction=None if directions is None else directions[every],
            travel=None if kept.travel is None else kept.travel[every],
        )
        stated = float(np.sqrt(np.mean(np.sum(u**2, axis=1))))
    return LackOfFit(joint, structure, structure * float(np.sqrt(np.mean(norm**2))), statistic, threshold, bins,
                     stated)  # fmt: skip


def _summed(tests: list[_Test]) -> tuple[float, float, int, float]:
    """The directions' tests of one resolution together: statistic, threshold, bins, and the structure (RMS)."""
    structure = float(np.sqrt(max(0.0, sum(t.excess for t in tests) / sum(t.points for t in tests))))
    return sum(t.statistic for t in tests), sum(t.threshold for t in tests), sum(t.bins for t in tests), structure


def lack_of_fit(model: VectorModel, points: PointSet, covariance: ParameterCovariance | None = None
                ) -> tuple[LackOfFit, ...]:  # fmt: skip
    """The joints whose sweep points the model leaves structure in, beyond what `covariance` states."""
    tests = (joint_lack_of_fit(model, points, joint, covariance) for joint in range(1, points.n_joints + 1))
    return tuple(t for t in tests if t is not None and t.found)


def zero_of(joint: int, joint_type: str) -> str | None:
    """The parameter that moves the target as the joint's own value does: its zero offset (dtheta1 too, which
    the gauge holds at 0); None for a prismatic joint, whose zero the model leaves to the next joint's d."""
    return f"dtheta{joint}" if joint_type == REVOLUTE else None


def counted(adjustment: Adjustment, points: PointSet, findings: tuple[LackOfFit, ...]
            ) -> tuple[VectorModel, ParameterCovariance]:  # fmt: skip
    """The adjustment's model and covariance with the structure found counted, so that every reader's u covers
    what the model leaves, on the swept ranges and beyond them.

    Where none of the joint errors are fitted, each revolute joint gets the UNFITTED_ORDERS harmonics of its
    transmission error and its lost motion, at 0 (its predictions unchanged: a lost motion of 0 counts where a
    pose's direction is told), each of std the largest structure found on a revolute joint: the geometry
    absorbed a part of what was there, and the joints of one arm have drives alike, a structure below the test's
    reach on one of them as likely as the one found on another; or, where larger, the value the term would take
    (_measured): on continuous sweeps of the simulated arm (seeds 1-10), 2u then held 98-100 % of the
    coordinates within the swept ranges, 59-100 % (mean 84 %) with the structure alone. The fitted parameters
    move with what the coefficients would be (G = (J'J)^-1 J' J_t, the fit's shift per coefficient), so that
    C = [[C + G P G', -G P], [-P G', P]]; then each finding's RMS as an offset of its joint's zero (widened). Where
    they are fitted, what is left (a harmonic drive's ripple, the lost motion's take-up after a reversal: no
    harmonic of a low order) is that offset alone; harmonics above the fitted ones, nearly collinear with them
    over a swept range, made the fitted ones' stds meaningless (0.3 mrad) and held no more of the errors (2u 96 %
    either way, seeds 1-10).
    Measured on the simulated arm's 56 stops, seeds 1-10: 2u held 74-100 % (median 97 %) of the coordinates within
    the swept ranges and 94-100 % over the joints' whole ranges, against 55-97 % and 55-94 % with the zeros alone.
    `points`: as fitted (at the fitted clock offset)."""
    model = adjustment.model
    assert adjustment.covariance is not None  # the vector adjustment's
    sizes = [f.structure for f in findings if model.joint_types[f.joint - 1] == REVOLUTE]
    names, matrix = list(adjustment.names), adjustment.covariance
    if sizes and not any(transmission_term(n) for n in model.parameters):
        model = model.with_joint_errors(UNFITTED_ORDERS, lost_motion=True)
        unfitted = [n for n in (*transmission_names(model.joint_types, UNFITTED_ORDERS),
                                *lost_motion_names(model.joint_types)) if n not in names]  # fmt: skip
        # J'J_t from the normal matrix of both: the model with the terms at 0 predicts as the fitted one does.
        # Every k-th point of a stream, COUNTED_POINTS at most: the normal matrix's blocks keep their ratio G.
        sample = points.select(slice(None, None, -(-len(points) // COUNTED_POINTS)))
        both = ChunkedResiduals(model, [*names, *unfitted], sample)
        gram, k = both.gram(both.start()), len(names)  # not its factor: the unfitted columns may be near the fitted
        normal = gram[0]
        G = np.linalg.solve(normal[:k, :k], normal[:k, k:])
        measured = _measured(*gram, k, 3 * len(sample))
        P = np.diag(np.maximum(max(sizes), np.abs(measured)) ** 2)
        matrix = np.block([[matrix + G @ P @ G.T, -G @ P], [-P @ G.T, P]])
        names += unfitted
    kept = [i for i, name in enumerate(names) if name != TIME_OFFSET]
    covariance = ParameterCovariance(tuple(names[i] for i in kept), matrix[np.ix_(kept, kept)])
    return model, widened(covariance, findings, model.joint_types)


def _measured(normal: np.ndarray, gradient: np.ndarray, square_sum: float, k: int, observations: int) -> np.ndarray:
    """The values of the parameters after the first k that a fit with them would give (one Gauss-Newton step from
    them at 0, of J'J `normal`, J'r `gradient` and r'r `square_sum`), where the data determine them beyond 3
    stds; 0 elsewhere (a lost motion from one direction or one speed, which a zero or the clock offset takes up:
    the column-scaled normal matrix, a little ridged, gives it a std beyond any value). On continuous sweeps the
    binned test sees less of a low-order harmonic than there is (each sweep's drift polynomial takes most of
    it): what the terms would take is what is left."""
    free = len(normal)
    scale = np.sqrt(np.diag(normal))
    scale = np.where(scale > 0, scale, 1.0)
    inverse = np.linalg.inv(normal / np.outer(scale, scale) + _RIDGE * np.eye(free)) / np.outer(scale, scale)
    step = inverse @ gradient
    left = max(square_sum - float(gradient @ step), 0.0)
    std = np.sqrt(np.diag(inverse) * left / max(observations - free, 1))
    return np.where(np.abs(step) > 3 * std, step, 0.0)[k:]


def widened(covariance: ParameterCovariance, findings: tuple[LackOfFit, ...], joint_types: tuple[str, ...]
            ) -> ParameterCovariance:  # fmt: skip
    """The covariance with each finding's structure counted as an unknown offset of its joint's zero, its
    variance added to the zero's (dtheta1 joins the names for it)."""
    names, matrix = list(covariance.names), covariance.matrix
    for finding in findings:
        name = zero_of(finding.joint, joint_types[finding.joint - 1])
        if name is None:
            continue
        if name not in names:
            names.append(name)
            matrix = np.pad(matrix, ((0, 1), (0, 1)))
        k = names.index(name)
        matrix = matrix.copy()
        matrix[k, k] += finding.structure**2
    return ParameterCovariance(tuple(names), matrix)
