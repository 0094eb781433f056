"""A joint's error map: its readings' angular residuals against its angle, out and back, and the identified curve."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.data.points import PointSet, travel_directions
from scara_cpa_ros.identification.time_offset import moving_sweeps
from scara_cpa_ros.identification.uncertainty import ParameterCovariance
from scara_cpa_ros.model.vector_model import VectorModel, joint_error_joint, transmission_term
from scara_cpa_ros.report.page import Z_95

STEP_RAD = 1e-6
"""The step of the central difference that gives the target's derivative with respect to a joint's value."""


@dataclass(frozen=True)
class ErrorMap:
    """Joint `joint`'s error beyond geometry, rad, at the readings of its continuous sweeps: the angular
    residual of each (the residual of the model without this joint's terms, along the target's path as the
    joint turns), and the identified curve out and back at the same angles with its 95 % band, the rest of the
    calibration held (see _given_the_rest)."""

    joint: int
    q: np.ndarray
    """(m,) the joint's encoder value at each reading, rad."""
    direction: np.ndarray
    """(m,) +1 out (the joint's value rising), -1 back."""
    residual: np.ndarray
    """(m,) the angular residual, rad."""
    curve: np.ndarray
    """(m,) the identified error at each reading's angle and direction, rad."""
    band: np.ndarray
    """(m,) the 95 % half-width of the curve, rad (0 where the calibration has no covariance)."""
    lost_motion: float
    """The identified lost motion, rad (0: none)."""
    lost_motion_std: float
    """Its std, as the calibration states it."""
    take_up: float = 0.0
    """The travel over which a reversal takes the lost motion up, rad (0: a step, or none identified)."""
    take_up_std: float = 0.0


def _terms(q: np.ndarray, direction: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    """(m, len(names)) the effect of each named term of one joint on its error, per radian of the term, at its
    angles q and directions."""
    columns = np.zeros((len(q), len(names)))
    for i, name in enumerate(names):
        term = transmission_term(name)
        if term is None:
            columns[:, i] = direction  # the lost motion: +lm out, -lm back
        else:
            _, part, order = term
            columns[:, i] = np.cos(order * q) if part == "c" else np.sin(order * q)
    return columns


def _given_the_rest(covariance: ParameterCovariance, names: tuple[str, ...]) -> np.ndarray:
    """The covariance of the named terms with every other parameter held at its value (the conditional one): a
    joint's curve trades with the geometry (an order-1 transmission error moves the target much as a shifted
    axis does), so that alone it is far less certain than the calibration's predictions; drawn over the
    residuals of that geometry, it is this certain."""
    index = [covariance.names.index(n) for n in names]
    rest = [i for i in range(len(covariance.names)) if i not in index]
    matrix = covariance.matrix
    own, cross = matrix[np.ix_(index, index)], matrix[np.ix_(index, rest)]
    if not rest:
        return np.asarray(own)
    return np.asarray(own - cross @ np.linalg.solve(matrix[np.ix_(rest, rest)], cross.T))


def error_maps(model: VectorModel, covariance: ParameterCovariance | None, points: PointSet) -> list[ErrorMap]:
    """The map of every revolute joint of `model` with terms beyond geometry that a continuous sweep of
    `points` moved (`points` at their readings' instants: the clock offset taken off)."""
    if points.dq is None:
        return []
    direction = travel_directions(points.dq)
    maps = []
    for joint in moving_sweeps(points):
        # A sweep's readings, at constant speed, see the lost motion taken up: its take-up is no part of the curve.
        own = [n for n in model.parameters if joint_error_joint(n) == joint and not n.startswith("take_up")]
        if not own:
            continue
        rows = (points.sweep == joint) & (points.dq[:, joint - 1] != 0)
        q, d = points.q[rows], direction[rows]
        without = VectorModel(model.joint_types, {**model.parameters, **dict.fromkeys(own, 0.0)}, model.T_tracker_base)
        reached = without.approached(q, d)
        step = np.zeros(points.n_joints)
        step[joint - 1] = STEP_RAD
        path = (without.target_in_tracker(reached + step) - without.target_in_tracker(reached - step)) / (2 * STEP_RAD)
        off = points.p_tracker[rows] - without.target_in_tracker(reached)
        residual = np.einsum("ij,ij->i", path, off) / np.einsum("ij,ij->i", path, path)
        names = tuple(own)
        values = np.array([model.parameters[n] for n in names])
        columns = _terms(q[:, joint - 1], d[:, joint - 1], names)
        band, std = np.zeros(len(q)), {}
        if covariance is not None and set(names) <= set(covariance.names):
            conditional = _given_the_rest(covariance, names)
            band = Z_95 * np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", columns, conditional, columns), 0.0))
            std = covariance.std()
        maps.append(ErrorMap(joint, q[:, joint - 1], d[:, joint - 1], residual, columns @ values, band,
                             float(model.parameters.get(f"lm{joint}", 0.0)), std.get(f"lm{joint}", 0.0),
                             float(model.parameters.get(f"take_up{joint}", 0.0)),
                             std.get(f"take_up{joint}", 0.0)))  # fmt: skip
    return maps
