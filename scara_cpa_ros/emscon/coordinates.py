"""A tracker's dVal1-3 in the units and coordinate system type set, to and from metres in the tracker's
right-handed frame (REP 103), and its stds and covariances likewise.

RHR: x, y, z. SCW (spherical, clockwise): dVal1 the horizontal angle Hz, clockwise seen from +z, from +x;
dVal2 the zenith angle V, from +z; dVal3 the distance d: x = d sin V cos Hz, y = -d sin V sin Hz,
z = d cos V. The header names these types without their formulas: this is the convention we take (it is
the theodolite's), and emscon_sim serves it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.emscon.packets import ANGLE_RAD, LENGTH_M, AngleUnit, CoordinateSystemType, LengthUnit
from scara_cpa_ros.errors import TpiError

SUPPORTED = (CoordinateSystemType.RHR, CoordinateSystemType.SCW)


@dataclass(frozen=True)
class TrackerUnits:
    """What the tracker's values are in: set by SetUnits and SetCoordinateSystemType."""

    length: LengthUnit = LengthUnit.MILLIMETER
    angle: AngleUnit = AngleUnit.DEGREE
    system: CoordinateSystemType = CoordinateSystemType.RHR

    def __post_init__(self) -> None:
        if self.system not in SUPPORTED:
            raise TpiError(f"coordinate system type {self.system.name}: only RHR and SCW are read")

    def _scales(self) -> np.ndarray:
        """SI per unit of dVal1, 2, 3."""
        length, angle = LENGTH_M[self.length], ANGLE_RAD[self.angle]
        return np.array([length] * 3 if self.system == CoordinateSystemType.RHR else [angle, angle, length])

    def to_metres(self, values: np.ndarray) -> np.ndarray:
        """(n, 3) dVal1-3 as the tracker gives them -> (n, 3) x, y, z in metres."""
        v: np.ndarray = np.asarray(values, dtype=float).reshape(-1, 3) * self._scales()
        if self.system == CoordinateSystemType.RHR:
            return v
        hz, zenith, d = v.T
        return np.column_stack([d * np.sin(zenith) * np.cos(hz), -d * np.sin(zenith) * np.sin(hz), d * np.cos(zenith)])

    def from_metres(self, p: np.ndarray) -> np.ndarray:
        """(n, 3) x, y, z in metres -> dVal1-3 as the tracker gives them."""
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        if self.system == CoordinateSystemType.SCW:
            d = np.linalg.norm(p, axis=1)
            hz = np.mod(-np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi)
            p = np.column_stack([hz, np.arccos(np.clip(p[:, 2] / np.where(d > 0, d, 1.0), -1.0, 1.0)), d])
        return np.asarray(p / self._scales())

    def covariance_to_metres(self, values: np.ndarray, covariance: np.ndarray) -> np.ndarray:
        """(n, 3, 3) the covariance of dVal1-3 (their units squared) -> of x, y, z in m^2 (the conversion's
        Jacobian at each value: first order, as every tracker's own figures are)."""
        v = np.asarray(values, dtype=float).reshape(-1, 3)
        scaled = covariance * np.einsum("i,j->ij", self._scales(), self._scales())
        if self.system == CoordinateSystemType.RHR:
            return np.asarray(scaled)
        hz, zenith, d = (v * self._scales()).T
        s, c, sh, ch = np.sin(zenith), np.cos(zenith), np.sin(hz), np.cos(hz)
        J = np.zeros((len(v), 3, 3))
        J[:, 0] = np.column_stack([-d * s * sh, d * c * ch, s * ch])
        J[:, 1] = np.column_stack([-d * s * ch, -d * c * sh, -s * sh])
        J[:, 2] = np.column_stack([np.zeros(len(v)), -d * s, c])
        return np.asarray(J @ scaled @ np.swapaxes(J, 1, 2))


def covariance_of(std: np.ndarray, covar_12_13_23: np.ndarray | None) -> np.ndarray:
    """(n, 3, 3) from (n, 3) stds and (n, 3) covariances 12, 13, 23 (zero where the tracker gives none)."""
    std = np.asarray(std, dtype=float).reshape(-1, 3)
    covariance = np.zeros((len(std), 3, 3))
    covariance[:, [0, 1, 2], [0, 1, 2]] = std**2
    if covar_12_13_23 is not None:
        c = np.asarray(covar_12_13_23, dtype=float).reshape(-1, 3)
        for k, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
            covariance[:, i, j] = covariance[:, j, i] = c[:, k]
    return covariance
