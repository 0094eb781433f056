"""An adjustment's residuals and Jacobian over many points, a chunk of points at a time: the QR factor of the
Jacobian, and the reduced problem the solver fits in place of all 3N residuals."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_triangular

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.shared_errors import SharedErrors
from scara_cpa_ros.identification.tracker_residuals import TrackerResiduals, start_values, whitening_of
from scara_cpa_ros.model.vector_model import VectorModel

CHUNK_POINTS = 16384
"""Points a chunk: its Jacobian (3 rows a point, some 30 columns) is about 12 MB, so that at 10^6 readings a fit
holds a chunk's frames and Jacobian, not the whole's 0.7 GB and 0.4 GB; and a chunk's arrays stay in cache."""


GRAM_CONDITION = 1e5
"""Up to this condition number of the column-scaled Jacobian, its factor comes from J'J (a Cholesky factor: a
quarter of QR's time); beyond it J'J, its square, loses digits a float holds, and QR gives it."""


def _cholesky_factor(normal: np.ndarray) -> np.ndarray | None:
    """R, upper triangular, with R'R = normal, where the column-scaled normal's condition number is within
    GRAM_CONDITION^2; else None."""
    scale = np.sqrt(np.diag(normal))
    if not np.all(scale > 0):
        return None
    try:
        L = np.linalg.cholesky(normal / np.outer(scale, scale))
    except np.linalg.LinAlgError:
        return None
    singular = np.linalg.svd(L, compute_uv=False)  # the column-scaled J's
    if singular[0] > GRAM_CONDITION * singular[-1]:
        return None
    return np.asarray((scale[:, None] * L).T)


def weighed(whitening: np.ndarray | None, values: np.ndarray) -> np.ndarray:
    """Values of each point's residual (m, 3) or (m, 3, k), weighted as the residuals are (no change without a
    whitening)."""
    if whitening is None:
        return values
    if values.ndim == 2:
        return np.asarray(np.einsum("nij,nj->ni", whitening, values))
    return np.asarray(np.einsum("nij,njk->nik", whitening, values, optimize=True))


@dataclass(frozen=True)
class Chunk:
    """Some points' residuals, as fitted: their rows in the whole, their problem (the frames it computes go with
    it) and their whitening (None: not weighted)."""

    rows: slice
    problem: TrackerResiduals
    whitening: np.ndarray | None

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """(m, 3) at x."""
        return weighed(self.whitening, self.problem.residuals(x).reshape(-1, 3))

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """(3m, free) at x, written into one array at each call (copy it to keep it)."""
        J = self.problem.jacobian(x)
        if self.whitening is None:
            return J
        return weighed(self.whitening, J.reshape(-1, 3, J.shape[1])).reshape(J.shape)

    def joint_columns(self, x: np.ndarray) -> np.ndarray:
        """(m, 3, n) the residuals' derivatives with respect to each joint's value at x."""
        return weighed(self.whitening, self.problem.joint_columns(x))


@dataclass(frozen=True)
class Factor:
    """[J r] = Q [[R, z], [0, rho]] at x, of the residuals r (3N,) and their Jacobian J (3N, free) as fitted."""

    R: np.ndarray
    """(free, free) upper triangular: J'J = R'R."""
    z: np.ndarray
    """(free,) Q'r: J'r = R'z."""
    rho: float
    """What no step of the linearized problem takes away: r'r = z'z + rho^2."""
    effects: np.ndarray | None = None
    """The held joints' rest errors' sums J' c at x (SharedErrors), where the problem counts them."""
    residuals: tuple[np.ndarray, np.ndarray] | None = None
    """r (3N,) as fitted, and in metres, at x (ChunkedResiduals.residuals): taken on the factor's pass."""

    @property
    def normal(self) -> np.ndarray:
        """J'J."""
        return np.asarray(self.R.T @ self.R)


class ChunkedResiduals:
    """The residuals of `points` and their Jacobian at x, as TrackerResiduals.of_points gives them, weighted where
    the points carry stated covariances (each reading's residual times the inverse of its covariance's Cholesky
    factor: no unit) and taken CHUNK_POINTS points at a time."""

    def __init__(self, model: VectorModel, names: list[str], points: PointSet, time_offset_s: float = 0.0,
                 chunk_points: int | None = None, shared: SharedErrors | None = None):  # fmt: skip
        """`shared`: the held joints' rest errors, whose sums each factor then carries (its Jacobian's pass)."""
        self.model, self.names, self.points = model, names, points
        self.time_offset_s, self.shared = time_offset_s, shared
        self.chunk_points = CHUNK_POINTS if chunk_points is None else chunk_points
        self._directions = points.directions
        # Points of one chunk keep theirs, and with it its frames at the last x: the solver asks for the residuals
        # and then the Jacobian at the same x (a Monte Carlo's thousand small fits); many chunks' frames are not kept.
        self._only = self._chunk(0) if len(points) <= self.chunk_points else None

    @property
    def weighted(self) -> bool:
        return self.points.covariance is not None

    def start(self) -> np.ndarray:
        """x at the model (its parameters' values, 0 for the base components)."""
        return start_values(self.model, self.names, self.time_offset_s)

    def chunks(self) -> Iterator[Chunk]:
        """Each chunk of the points, in order."""
        if self._only is not None:
            yield self._only
            return
        for first in range(0, len(self.points), self.chunk_points):
            yield self._chunk(first)

    def _chunk(self, first: int) -> Chunk:
        """The chunk from point `first`: views of the points' arrays (as TrackerResiduals.of_points takes them),
        with the directions of travel worked out once for all chunks and passes."""
        rows = slice(first, min(first + self.chunk_points, len(self.points)))
        p = self.points
        dq = None if p.dq is None else p.dq[rows]
        directions = None if self._directions is None else self._directions[rows]
        travel = None if p.travel is None else p.travel[rows]
        problem = TrackerResiduals(self.model, self.names, p.q[rows], p.p_tracker[rows], dq, self.time_offset_s,
                                   directions, travel)  # fmt: skip
        return Chunk(rows, problem, None if p.covariance is None else whitening_of(p.covariance[rows]))

    def residuals(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(3N,) the residuals at x as fitted, and in metres (the same array where the points are not weighted)."""
        out = self._residual_arrays()
        for chunk in self.chunks():
            _written(chunk, x, out)
        return out

    def _residual_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        fitted = np.empty(3 * len(self.points))
        return fitted, (np.empty_like(fitted) if self.weighted else fitted)

    def square_sum(self, x: np.ndarray) -> float:
        """r'r at x, of the residuals as fitted."""
        return float(sum(np.sum(chunk.residuals(x) ** 2) for chunk in self.chunks()))

    def gram(self, x: np.ndarray, effects: np.ndarray | None = None,
             residuals: tuple[np.ndarray, np.ndarray] | None = None
             ) -> tuple[np.ndarray, np.ndarray, float]:  # fmt: skip
        """J'J, J'r and r'r at x, summed chunk by chunk; the held joints' sums added into `effects`, and the
        residuals written into `residuals` (as fitted, in metres), where given."""
        free = len(self.names)
        normal, gradient, square_sum = np.zeros((free, free)), np.zeros(free), 0.0
        for r, J in self._linearized(x, effects, residuals):
            normal += J.T @ J
            gradient += J.T @ r
            square_sum += float(r @ r)
        return normal, gradient, square_sum

    def factor(self, x: np.ndarray) -> Factor:
        """The factor of [J r] at x: from J'J, J'r and r'r summed chunk by chunk where the column-scaled J's
        condition number is within GRAM_CONDITION, else by QR (each chunk's rows under the factor so far); with
        the held joints' sums, where the problem counts them, and the residuals at x (a pass saved: the solver's
        last Jacobian is at its solution, whose residuals the adjustment keeps)."""
        effects = None if self.shared is None else self.shared.zeros()
        residuals = self._residual_arrays()
        normal, gradient, square_sum = self.gram(x, effects, residuals)
        R = _cholesky_factor(normal)
        if R is None:
            return self._qr_factor(x, effects, residuals)
        z = solve_triangular(R, gradient, trans="T")
        return Factor(R, z, float(np.sqrt(max(square_sum - float(z @ z), 0.0))), effects, residuals)

    def _qr_factor(self, x: np.ndarray, effects: np.ndarray | None, residuals: tuple[np.ndarray, np.ndarray]
                   ) -> Factor:  # fmt: skip
        """By QR, the held joints' sums and the residuals already made (`effects`, `residuals`)."""
        free = len(self.names)
        upper = np.zeros((0, free + 1))
        for chunk in self.chunks():
            r = residuals[0][3 * chunk.rows.start : 3 * chunk.rows.stop]
            upper = np.asarray(np.linalg.qr(np.vstack([upper, np.column_stack([chunk.jacobian(x), r])]), mode="r"))
        upper = np.vstack([upper, np.zeros((free + 1 - len(upper), free + 1))])
        return Factor(upper[:free, :free], upper[:free, free], float(abs(upper[free, free])), effects, residuals)

    def _linearized(self, x: np.ndarray, effects: np.ndarray | None, residuals: tuple[np.ndarray, np.ndarray] | None
                    ) -> Iterator[tuple[np.ndarray, np.ndarray]]:  # fmt: skip
        """Each chunk's residuals (3m,) and Jacobian (3m, free) at x, as fitted; the held joints' sums added into
        `effects`, and the residuals written into `residuals`, on the way, where given."""
        for chunk in self.chunks():
            J = chunk.jacobian(x)
            if self.shared is not None and effects is not None:
                self.shared.add(effects, chunk.rows, J, chunk.joint_columns(x))
            yield (chunk.residuals(x) if residuals is None else _written(chunk, x, residuals)).ravel(), J

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """(3N, free) the whole Jacobian at x, as fitted: for a planner's points, not a campaign's 10^6 readings."""
        return np.vstack([chunk.jacobian(x).copy() for chunk in self.chunks()])


class ReducedProblem:
    """What least_squares fits in place of the 3N residuals r(x) of a ChunkedResiduals: f(x) = (0, ..., 0, |r(x)|),
    free + 1 values, with the Jacobian F = [(I - c w w') R; w' R], where [J r] = Q [[R, z], [0, rho]],
    w = z / |r| and c = |r| / (|r| + rho). Then F'F = J'J and F'f = J'r: the cost, its gradient and the
    Gauss-Newton matrix are the full problem's at every x, and so is every step the solver takes, on free + 1
    rows in place of 3N. f needs the residuals alone (a trial step's), F the Jacobian (an accepted step's), as
    the solver asks for them; the factor at the last x it was made at is kept.

    Over several chunks, f at a trial x makes its factor too, on the same pass over the readings: the solver
    asks for the Jacobian at each trial it accepts, and near the solution it accepts them (at 10^6 readings of
    the shipped joint-errors plan, every one: three passes of the residuals alone saved, 1 s); a trial refused
    costs the Jacobian's part of a pass. One chunk keeps its frames from the residuals to the Jacobian."""

    def __init__(self, problem: ChunkedResiduals):
        self.problem = problem
        self._factor: tuple[bytes, Factor] | None = None

    def fun(self, x: np.ndarray) -> np.ndarray:
        out = np.zeros(len(self.problem.names) + 1)
        kept = self._factor is not None and self._factor[0] == np.asarray(x, dtype=float).tobytes()
        # At the x of the factor kept (the start: refused or not before the solver's first call), its |r|.
        made = kept or self.problem.chunk_points < len(self.problem.points)
        out[-1] = _norm(self.factor(x)) if made else np.sqrt(self.problem.square_sum(x))
        return out

    def factor(self, x: np.ndarray) -> Factor:
        key = np.asarray(x, dtype=float).tobytes()
        if self._factor is None or self._factor[0] != key:
            self._factor = (key, self.problem.factor(x))
        return self._factor[1]

    def jac(self, x: np.ndarray) -> np.ndarray:
        factor = self.factor(x)
        norm = _norm(factor)
        if norm == 0.0:  # the points fitted exactly: no gradient
            return np.vstack([factor.R, np.zeros(len(factor.z))])
        w = factor.z / norm
        c = norm / (norm + factor.rho)
        wR = w @ factor.R
        return np.vstack([factor.R - c * np.outer(w, wR), wR])


def _written(chunk: Chunk, x: np.ndarray, out: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """The chunk's residuals at x as fitted (m, 3), written at its rows into `out`: as fitted, and in metres."""
    metres = chunk.problem.residuals(x).reshape(-1, 3)
    fitted = weighed(chunk.whitening, metres)
    where = slice(3 * chunk.rows.start, 3 * chunk.rows.stop)
    out[1][where] = metres.ravel()
    out[0][where] = fitted.ravel()
    return fitted


def _norm(factor: Factor) -> float:
    """|r|, from the factor: z'z + rho^2 = r'r."""
    return float(np.hypot(np.linalg.norm(factor.z), factor.rho))
