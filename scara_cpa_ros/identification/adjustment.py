"""Least-squares adjustment of a vector model over tracker points, with the gauge fixed and uncertainties."""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_triangular

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import IdentifiabilityError, ModelError
from scara_cpa_ros.identification.chunked import ChunkedResiduals, Factor, ReducedProblem
from scara_cpa_ros.identification.shared_errors import SharedErrors
from scara_cpa_ros.identification.tracker_residuals import BASE_COMPONENTS, TIME_OFFSET, perturbed_model
from scara_cpa_ros.model.vector_model import (
    VectorModel,
    is_joint_error_name,
    lost_motion_names,
    parameter_names,
    transmission_names,
)

GAUGE_FIXED = ("dtheta1", "base_tz")
"""The vector model's two gauge freedoms, fixed: dtheta1 trades with the base frame's turn about
z1, and O1 may slide along axis 1. With them held, O1 stays where axis 1 crosses the plane of the
starting base frame (CPA: the plane of the joint-1 circle) and x1 is x1' at q1 = 0."""


def vector_free(joint_types: tuple[str, ...], continuous: bool = False, order: int = 0) -> list[str]:
    """What the vector model's adjustment fits: every model parameter and base component but GAUGE_FIXED;
    with `order`, each revolute joint's transmission-error coefficients of orders 1 to `order` and, for a
    continuous campaign's points (which show each direction of travel), its lost motion; and the time offset
    of a continuous campaign's points."""
    free = [n for n in (*parameter_names(joint_types), *BASE_COMPONENTS) if n not in GAUGE_FIXED]
    free += transmission_names(joint_types, order)
    if order and continuous:
        free += lost_motion_names(joint_types)
    return [*free, TIME_OFFSET] if continuous else free


# Healthy campaigns give condition numbers of 10 to 1e4; an exact rank deficiency shows as 1e9 or more.
_CONDITION_LIMIT = 1e8
_DEAD_COLUMN = 1e-9


@dataclass(frozen=True)
class Adjustment:
    model: VectorModel
    std: dict[str, float]
    """Standard deviation of each free parameter, model parameters and base components alike."""
    sigma_m: float
    """Residual standard deviation of one coordinate (a posteriori), m: of the residuals in metres, weighted
    fit or not."""
    condition_number: float
    """Of the Jacobian with columns scaled to unit norm."""
    dof: int
    names: tuple[str, ...] = ()
    """The free parameters and base components, in the order of `covariance`."""
    covariance: np.ndarray | None = None
    """(free, free) of the free parameters and base components together, SI, a posteriori."""
    residuals: np.ndarray | None = None
    """(3N,) at the solution, point by point: m, or, where the points carry stated covariances, weighted by
    them (each point's residual times the inverse of its covariance's Cholesky factor: no unit)."""
    problem: ChunkedResiduals | None = None
    """The residuals of the points as fitted, chunk by chunk: their Jacobian at `x`."""
    x: np.ndarray | None = None
    """The solution, as `problem` takes it (the base components as a turn and shift of the starting model's)."""
    factor: Factor | None = None
    """Of the residuals' Jacobian at the solution (weighted as they are): J'J = R'R."""
    time_offset_s: float | None = None
    """The fitted TIME_OFFSET (its std in `std`), when it was free."""
    residuals_m: np.ndarray | None = None
    """(3N,) at the solution in metres, weighted fit or not."""
    weighted: bool = False
    """Whether each reading was weighted by its stated covariance (generalized least squares)."""


def free_names(joint_types: tuple[str, ...], free: Collection[str]) -> list[str]:
    """The free parameters, base components, transmission-error coefficients and time offset, in the
    adjustment's order."""
    terms = [n for n in free if is_joint_error_name(n)]  # in the order given
    return [*(n for n in (*parameter_names(joint_types), *BASE_COMPONENTS) if n in free), *terms,
            *([TIME_OFFSET] if TIME_OFFSET in free else [])]  # fmt: skip


def refuse_if_unidentifiable(jac: np.ndarray, names: list[str]) -> float:
    """The condition number of the column-scaled Jacobian; an IdentifiabilityError naming the parameters
    involved when a column is zero or the condition number is beyond what a campaign can identify."""
    scale = np.linalg.norm(jac, axis=0)
    # A column a billion times weaker than the strongest is rounding, not information.
    dead = [name for name, s in zip(names, scale, strict=True) if not s > _DEAD_COLUMN * scale.max()]
    if dead:
        raise IdentifiabilityError(
            f"the points carry no information on {', '.join(dead)}: add sweeps that move the joints involved"
        )
    if jac.shape[0] < jac.shape[1]:
        raise IdentifiabilityError(
            f"{jac.shape[0] // 3} points give {jac.shape[0]} equations for {jac.shape[1]} unknowns: measure more poses"
        )
    # The scaled normal matrix gives the singular values in one pass over J, exactly enough while the
    # condition number is below 1e6; nearer the limit its square loses them, and J = Q R decides.
    eigenvalues, eigenvectors = np.linalg.eigh((jac.T @ jac) / np.outer(scale, scale))
    if eigenvalues[0] > 1e-12 * eigenvalues[-1]:
        condition, weakest = float(np.sqrt(eigenvalues[-1] / eigenvalues[0])), eigenvectors[:, 0]
    else:
        singular = np.linalg.svd(np.linalg.qr(jac, mode="r") / scale)
        s = singular.S
        condition, weakest = (float(s[0] / s[-1]) if s[-1] > 0 else np.inf), singular.Vh[-1]
    if condition > _CONDITION_LIMIT:
        weights = np.abs(weakest)
        involved = [name for name, w in zip(names, weights, strict=True) if w > 0.2 * weights.max()]
        raise IdentifiabilityError(
            f"the points cannot identify {', '.join(involved)} separately (condition number {condition:.2g}): "
            "add poses that move the joints involved, or fix some of these parameters"
        )
    return condition


def adjust(model: VectorModel, points: PointSet, free: Collection[str], time_offset_s: float = 0.0,
           shared_errors: bool = True) -> Adjustment:  # fmt: skip
    """Least squares of tracker-point residuals over the free parameters, started from `model` (and the
    time offset `time_offset_s`, at which it stays unless TIME_OFFSET is free). The covariance is the
    residuals' (a posteriori) and, for a continuous campaign's points, what the rest errors of the joints
    held still in each sweep add (a priori, ReadingNoise's repeatability: the residuals cannot show them).
    Where the points carry stated covariances, each reading is weighted by its own (generalized least squares).

    `shared_errors` false leaves the held joints' rest errors out of the covariance: for fits whose solution alone
    is used (a cross-validation's).

    `free` names model parameters, BASE_COMPONENTS and TIME_OFFSET; the others keep their values. The solver
    fits the reduced problem (chunked.ReducedProblem): the same steps as on all residuals, in a chunk's memory.
    """
    names = free_names(model.joint_types, free)
    n_equations = 3 * len(points)
    if n_equations <= len(names):
        raise IdentifiabilityError(
            f"{len(points)} points give {n_equations} equations for {len(names)} parameters: measure more points"
        )
    if TIME_OFFSET not in names:
        points, time_offset_s = points.at_time_offset(time_offset_s), 0.0
    shared = SharedErrors.of(points, len(names)) if shared_errors else None
    reduced = ReducedProblem(ChunkedResiduals(model, names, points, time_offset_s, shared=shared))
    x0 = reduced.problem.start()
    # Refuse before fitting: on rank-deficient data the solver would wander off along the null space.
    refuse_if_unidentifiable(reduced.factor(x0).R, names)
    # scipy.optimize imported where it fits: imported with the package, it cost 0.5 s of the start of each node
    # and command that only reads a calibration (the compensator, the verifier, predict).
    from scipy.optimize import least_squares

    try:
        # Stopped where a step lowers the cost by less than 1e-10 of it: at 10^6 readings of the shipped
        # joint-errors plan every parameter is then within 2e-3 of its std of where 1e-13 puts it (a take-up
        # travel; the others within 1e-6). The take-up travels are the slowest, each Gauss-Newton step taking
        # them some 4 times nearer (their stops' noise against what tells them): at 1e-12, two more passes over
        # every reading, some 3 s at 10^6.
        fit = least_squares(reduced.fun, x0, jac=reduced.jac, method="lm", x_scale="jac", xtol=1e-14, ftol=1e-10,
                            gtol=1e-14)  # fmt: skip
    except ModelError:
        raise IdentifiabilityError(
            f"the least-squares adjustment of {', '.join(names)} diverged (an axis turned over): check the "
            "sweeps' joint values and labels"
        ) from None
    solved = perturbed_model(model, names, fit.x)
    offset = float(fit.x[names.index(TIME_OFFSET)]) if TIME_OFFSET in names else None
    problem, x = reduced.problem, fit.x
    factor = reduced.factor(x)  # the solver takes its last Jacobian at x: kept, not made again
    condition = refuse_if_unidentifiable(factor.R, names)
    dof = n_equations - len(names)
    residuals, metres = factor.residuals or problem.residuals(x)
    # The variance factor: of the residuals as fitted (a weighted fit's is 1 when the stated covariances hold).
    variance = float(residuals @ residuals) / dof
    R_inverse = solve_triangular(factor.R, np.eye(len(names)))
    covariance = variance * R_inverse @ R_inverse.T
    if shared is not None and factor.effects is not None:
        covariance += shared.covariance(factor.effects, factor.normal)
    std = {name: float(np.sqrt(covariance[i, i])) for i, name in enumerate(names)}
    sigma_m = float(np.sqrt(metres @ metres / dof))
    return Adjustment(solved, std, sigma_m, condition, dof, tuple(names), covariance, residuals, problem, x, factor,
                      offset, metres, problem.weighted)  # fmt: skip


def express_in_gauge_of(model: VectorModel, reference: VectorModel, q: np.ndarray) -> VectorModel:
    """The robot `model` as `reference`'s parameters best describe it, in `reference`'s gauge (its plane of O1 and
    dtheta1 = 0): how a simulator's truth is compared, parameter by parameter, with an identified model.

    Fits `reference`'s free parameters (its geometry and its joint-error terms) to the model's exact targets at
    the poses q, started from `reference`'s values; each pose reached from both sides where either has a lost
    motion. A joint error the reference does not carry (a higher harmonic) is taken up by the terms and the
    geometry it does carry, as an identification takes it: compared with the truth's own coefficients, a term
    traded with the geometry stood many stds off an identification that predicted within its noise.
    """
    # Exact targets at a side taken up tell no take-up travel.
    terms = [n for n in reference.parameters if is_joint_error_name(n) and not n.startswith("take_up")]
    sides = bool(model.lost_motion.any()) or bool(set(terms) & set(lost_motion_names(model.joint_types)))
    poses = np.vstack([q, q]) if sides else np.asarray(q, dtype=float)
    approach = np.vstack([np.ones_like(q), -np.ones_like(q)]) if sides else None
    p_tracker = model.target_in_tracker(poses if approach is None else model.approached(poses, approach))
    exact = PointSet.from_arrays(np.ones(len(poses)), poses, p_tracker, model.joint_types, approach=approach)
    expressed = adjust(reference, exact, [*vector_free(model.joint_types), *terms], shared_errors=False).model
    # A take-up travel is no gauge's: the model's own, where it has one.
    take_up = {n: model.parameters.get(n, 0.0) for n in reference.parameters if n.startswith("take_up")}
    return VectorModel(model.joint_types, {**expressed.parameters, **take_up}, expressed.T_tracker_base)
