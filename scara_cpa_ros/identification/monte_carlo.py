"""Monte Carlo uncertainty of an identification: the points re-measured by a tracker noise model, fitted again."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.adjustment import adjust
from scara_cpa_ros.identification.identify import Identification
from scara_cpa_ros.identification.tracker_residuals import BASE_COMPONENTS, TrackerResiduals
from scara_cpa_ros.model.vector_model import VectorModel

MAX_RUNS = 10_000
"""Enough for a std to 1 % (at 5 000 runs), and a few minutes of fits: more is refused before any."""


@dataclass(frozen=True)
class TrackerMpe:
    """A laser tracker's maximum permissible error, A + B * distance to the tracker, per coordinate, taken
    as a bound holding 95 % of the readings (normal: 1.96 standard deviations). A Leica AT960 class
    tracker: 15 um + 6 um/m."""

    constant_m: float = 15e-6
    per_m: float = 6e-6
    coverage_factor: float = 1.96

    def std(self, p_tracker: np.ndarray) -> np.ndarray:
        """(N,) standard deviation of each coordinate of a reading at p_tracker (N, 3), m."""
        return np.asarray(self.constant_m + self.per_m * np.linalg.norm(p_tracker, axis=1)) / self.coverage_factor


@dataclass(frozen=True)
class MonteCarlo:
    runs: int
    names: tuple[str, ...]
    """The free parameters and base components, as in the identification's covariance."""
    monte_carlo_std: dict[str, float]
    """The std of each over the runs."""
    linearised_std: dict[str, float]
    """Each one's std from the Jacobian at the solution under the same noise model."""


def _components(reference: VectorModel, fitted: VectorModel, names: tuple[str, ...]) -> np.ndarray:
    """The fitted values of `names`: parameters as they are, base components as the turn and shift of the
    fitted base frame in the reference's (the covariance's convention)."""
    relative = reference.T_tracker_base.inv() * fitted.T_tracker_base
    delta = np.concatenate([relative.rotation.as_rotvec(), relative.translation])
    return np.array([delta[BASE_COMPONENTS.index(n)] if n in BASE_COMPONENTS else fitted.parameters[n] for n in names])


def check_request(runs: int, method: str) -> None:
    """Refuses a Monte Carlo of other than 2 to MAX_RUNS runs, or by a method without a fit (not vector)."""
    if method != "vector" or not 2 <= runs <= MAX_RUNS:
        raise ScaraCpaError(f"--monte-carlo {runs}: give 2 to {MAX_RUNS} runs, with --method vector")


def monte_carlo(
    identification: Identification,
    points: PointSet,
    runs: int,
    noise: TrackerMpe,
    rng: np.random.Generator,
    progress: Callable[[int], None] | None = None,
) -> MonteCarlo:
    """`runs` re-identifications of the identified robot's exact points with noise of the model added,
    each fitted from the identification (the vector model's adjustment; the gauge stays fixed);
    `progress(done)` after each."""
    check_request(runs, identification.method)
    assert identification.covariance is not None  # a vector identification has one
    model, names = identification.model, identification.covariance.names
    # A continuous campaign's readings at the instants they were taken; its time offset held there.
    points = points.at_time_offset(identification.time_offset_s or 0.0)
    exact = model.target_in_tracker(points.q)
    std = noise.std(exact)
    problem = TrackerResiduals(model, list(names), points.q)
    J = problem.jacobian(problem.start()) / np.repeat(std, 3)[:, None]
    linearised = np.sqrt(np.diag(np.linalg.inv(J.T @ J)))
    start = _components(model, model, names)
    values = np.empty((runs, len(names)))
    for run in range(runs):
        measured = exact + rng.normal(0.0, 1.0, exact.shape) * std[:, None]
        remeasured = PointSet.from_arrays(points.sweep, points.q, measured, points.joint_types)
        values[run] = _components(model, adjust(model, remeasured, names).model, names)
        if progress is not None:
            progress(run + 1)
    spread = np.std(values - start, axis=0, ddof=1)
    return MonteCarlo(
        runs,
        names,
        dict(zip(names, map(float, spread), strict=True)),
        dict(zip(names, map(float, linearised), strict=True)),
    )
