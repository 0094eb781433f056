"""The uncertainty of what an identified model predicts: its parameters' covariance carried to the positions."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.identification.tracker_residuals import BASE_COMPONENTS, TIME_OFFSET, TrackerResiduals
from scara_cpa_ros.model.jacobian import joint_columns
from scara_cpa_ros.model.vector_model import VectorModel, parameter_unit


def component_unit(name: str) -> str:
    """SI unit of a model parameter, a base component (BASE_COMPONENTS: rad for the turns, m for the shifts)
    or the time offset (s)."""
    if name == TIME_OFFSET:
        return "s"
    if name in BASE_COMPONENTS:
        return "rad" if name in BASE_COMPONENTS[:3] else "m"
    return parameter_unit(name)


@dataclass(frozen=True)
class ParameterCovariance:
    """The joint covariance of the free parameters and base components of an identification, SI.

    A base component is a small turn (rad) about, or shift (m) along, the identified base frame's own
    axes: the true T_tracker_base is T_tracker_base * exp(turn, shift). What is not named is fixed (its
    variance 0): the gauge (dtheta1, base_tz).
    """

    names: tuple[str, ...]
    matrix: np.ndarray

    def std(self) -> dict[str, float]:
        return {name: float(np.sqrt(self.matrix[i, i])) for i, name in enumerate(self.names)}


def position_jacobian(
    model: VectorModel,
    names: tuple[str, ...],
    q: np.ndarray,
    frame: str,
    direction: np.ndarray | None = None,
    travel: np.ndarray | None = None,
) -> np.ndarray:
    """(N, 3, len(names)) derivative of the predicted target at poses q, each joint reached in its `direction`
    (None: all unknown) after its `travel` since its last reversal (model.taken_up), with respect to the named
    parameters and base components: in the tracker frame, or in the identified base frame (where the base
    components do not move it)."""
    q = np.atleast_2d(q)
    problem = TrackerResiduals(model, list(names), q, direction=direction, travel=travel)
    out = problem.jacobian(problem.start()).reshape(len(q), 3, len(names))
    if frame == "tracker":
        return out
    R_tracker_base = model.T_tracker_base.rotation.as_matrix()
    out = np.einsum("ji,njk->nik", R_tracker_base, out)  # the chain's columns back in the base frame
    for column, name in enumerate(names):
        if name in BASE_COMPONENTS:
            out[:, :, column] = 0.0
    return np.asarray(out)


def position_std(
    model: VectorModel,
    covariance: ParameterCovariance,
    q: np.ndarray,
    frame: str = "tracker",
    direction: np.ndarray | None = None,
    travel: np.ndarray | None = None,
) -> np.ndarray:
    """(N, 3) standard uncertainty (k = 1) of each predicted coordinate, m, each joint reached in its
    `direction` after its `travel` (model.approached; None: all unknown, all taken up): of the parameters, and,
    where a joint's direction is unknown (0), of its lost motion either way about the mean of both, as large as
    its value and its variance say (a lost motion at 0 that counts a lack of fit has a variance alone)."""
    q = np.atleast_2d(q)
    direction = np.zeros(q.shape) if direction is None else np.sign(direction)
    J = position_jacobian(model, covariance.names, q, frame, direction, travel)
    variance = np.einsum("nik,kl,nil->ni", J, covariance.matrix, J, optimize=True)
    std = covariance.std()
    lost = np.hypot(model.lost_motion, [std.get(f"lm{k}", 0.0) for k in range(1, model.n_joints + 1)])
    if lost.any():
        unknown = direction == 0
        columns = joint_columns(model, model.approached(q, direction, travel))
        if frame == "tracker":
            columns = np.einsum("ij,njk->nik", model.T_tracker_base.rotation.as_matrix(), columns, optimize=True)
        variance = variance + np.einsum("nik,nk->ni", columns**2, unknown * lost**2)
    return np.asarray(np.sqrt(variance))
