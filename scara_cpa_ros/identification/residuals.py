"""Residual figures of an identified model: per point, per sweep, and each joint's form defects."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.sweeps import RevoluteSweep, Sweep
from scara_cpa_ros.model.vector_model import VectorModel


@dataclass(frozen=True)
class ErrorFigures:
    mean_m: float
    max_m: float
    rms_m: float
    count: int

    @classmethod
    def of(cls, distances: np.ndarray) -> ErrorFigures:
        return cls(
            float(distances.mean()), float(distances.max()), float(np.sqrt(np.mean(distances**2))), len(distances)
        )


@dataclass(frozen=True)
class Residuals:
    overall: ErrorFigures
    per_sweep: dict[int, ErrorFigures]


@dataclass(frozen=True)
class JointForm:
    """Form defects of a joint's sweep (paper fig. 10): width of the band that holds its points."""

    flatness_m: float | None
    """Revolute: spread of the points about their least-squares plane."""
    roundness_m: float | None
    """Revolute: spread of the projected points about their least-squares circle."""
    straightness_m: float | None
    """Prismatic: largest distance of a point to its least-squares line."""


def prediction_errors(model: VectorModel, points: PointSet) -> np.ndarray:
    """Distance between each measured point and where the model puts the target, each joint on the side of its
    lost motion its travel or approach gives (not known: the mean of both)."""
    directions = points.directions
    q = points.q if directions is None else model.approached(points.q, directions, points.travel)
    return np.asarray(np.linalg.norm(model.target_in_tracker(q) - points.p_tracker, axis=1))


def residuals(model: VectorModel, points: PointSet, residuals_m: np.ndarray | None = None) -> Residuals:
    """The model's prediction errors at the points, overall and per sweep; from `residuals_m` (3N,), predicted
    minus measured, where they are at hand (an adjustment's at its solution: at 10^6 points, a pass saved)."""
    distances = (prediction_errors(model, points) if residuals_m is None else
                 np.linalg.norm(residuals_m.reshape(-1, 3), axis=1))  # fmt: skip
    per_sweep = {int(s): ErrorFigures.of(distances[points.sweep == s]) for s in np.unique(points.sweep)}
    return Residuals(ErrorFigures.of(distances), per_sweep)


def joint_forms(sweeps: dict[int, Sweep]) -> dict[int, JointForm]:
    forms = {}
    for joint, sweep in sweeps.items():
        if isinstance(sweep, RevoluteSweep):
            forms[joint] = JointForm(sweep.plane.flatness, sweep.circle.roundness, None)
        else:
            forms[joint] = JointForm(None, None, sweep.line.straightness)
    return forms
