"""The drift test: measured points against a calibration's prediction, its covariance and the noise, by chi-square."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.special import chdtrc, chdtri

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.identification.uncertainty import component_unit, position_jacobian
from scara_cpa_ros.model import ReadingNoise

FALSE_ALARM = 0.01
"""The default chance that the check calls an unchanged robot changed."""
SUSPECTS = 3
"""How many of the parameters most likely to have moved a check names."""
NOISE = ReadingNoise()
"""The noise a check takes unless told: ReadingNoise's defaults, which the simulated instruments share."""


@dataclass(frozen=True)
class Suspect:
    """A parameter (or base component) that alone would best explain the deviations: its change, SI, with std."""

    name: str
    unit: str
    change: float
    std: float
    explained: float
    """How much of the chi-square statistic that change alone removes."""


@dataclass(frozen=True)
class DriftReport:
    """A drift check's figures, SI, and its verdict."""

    q: np.ndarray
    """(K, n) the measured poses' joint values."""
    measured: np.ndarray
    """(K, 3) the readings, tracker frame."""
    predicted: np.ndarray
    """(K, 3) the calibration's prediction of them."""
    noise_m: float
    """The RMS std of one measured coordinate that the test took (ReadingNoise), m."""
    statistic: float
    dof: int
    false_alarm: float
    threshold: float
    p_value: float
    suspects: tuple[Suspect, ...]

    @property
    def changed(self) -> bool:
        return self.statistic > self.threshold

    @property
    def deviations_m(self) -> np.ndarray:
        return np.asarray(np.linalg.norm(self.measured - self.predicted, axis=1))

    def encode(self) -> dict[str, Any]:
        return {
            "format": "scara_cpa_ros/drift_check", "format_version": 1,
            "q": self.q.tolist(), "measured_m": self.measured.tolist(), "predicted_m": self.predicted.tolist(),
            "noise_m": self.noise_m, "statistic": self.statistic, "dof": self.dof, "false_alarm": self.false_alarm,
            "threshold": self.threshold, "p_value": self.p_value, "changed": self.changed,
            "suspects": [{"name": s.name, "unit": s.unit, "change": s.change, "std": s.std, "explained": s.explained}
                         for s in self.suspects],
        }  # fmt: skip


def usable_for_drift(document: CalibrationDocument, where: str) -> np.ndarray:
    """The calibration's covariance matrix, which the test needs; a ScaraCpaError saying why a calibration
    cannot serve."""
    if document.covariance is None:
        raise ScaraCpaError(
            f"{where}: a {document.method} calibration without a covariance: a drift check needs the "
            "prediction's uncertainty; calibrate with the vector model"
        )
    return document.covariance.matrix


def drift_check(
    document: CalibrationDocument,
    q: np.ndarray,
    measured: np.ndarray,
    where: str,
    false_alarm: float = FALSE_ALARM,
    noise: ReadingNoise = NOISE,
    direction: np.ndarray | None = None,
    travel: np.ndarray | None = None,
) -> DriftReport:
    """Whether the readings `measured` (K, 3) at poses `q`, each joint approached in its `direction` (K, n; None
    not known: the mean of both sides of a lost motion), are what the calibration predicts: the statistic
    r' S^-1 r of every coordinate's deviation r, S the prediction's covariance (J C J') plus each reading's
    noise, chi-square with 3K degrees of freedom when the robot is unchanged; and the parameters that alone
    would best explain r."""
    covariance = usable_for_drift(document, where)
    assert document.covariance is not None
    names = document.covariance.names
    model = document.model
    predicted = model.target_in_tracker(q if direction is None else model.approached(q, direction, travel))
    r = (measured - predicted).ravel()
    J = position_jacobian(model, names, q, "tracker", direction, travel).reshape(len(r), len(names))
    readings = noise.covariance(document.model, q)
    S = J @ covariance @ J.T
    for k, block in enumerate(readings):
        S[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] += block
    noise_m = float(np.sqrt(np.trace(readings, axis1=1, axis2=2).mean() / 3))
    factor = cho_factor(S)
    weighted = cho_solve(factor, r)
    statistic = float(r @ weighted)
    dof = len(r)
    # One parameter at a time: its change d minimising (r - g d)' S^-1 (r - g d), and what that removes.
    gain = cho_solve(factor, J)
    a, b = J.T @ weighted, np.einsum("ij,ij->j", J, gain)
    # A parameter that moves none of the poses (a lost motion where no direction is told) explains nothing.
    explained = np.divide(a**2, b, out=np.zeros_like(a), where=b > 0)
    order = np.argsort(-explained)[:SUSPECTS]
    suspects = tuple(
        Suspect(names[k], component_unit(names[k]), float(a[k] / b[k]), float(1 / np.sqrt(b[k])), float(explained[k]))
        for k in order
    )
    # The chi-square quantile and tail from scipy.special: scipy.stats would add 1.5 s to every node's start.
    threshold = float(chdtri(dof, false_alarm))
    p_value = float(chdtrc(dof, statistic))
    return DriftReport(q, measured, predicted, noise_m, statistic, dof, false_alarm, threshold, p_value, suspects)
