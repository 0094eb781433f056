"""The noise of one reading of a stopped robot: the laser tracker's and the robot's repeatability."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.model.jacobian import joint_columns
from scara_cpa_ros.model.vector_model import REVOLUTE, VectorModel


@dataclass(frozen=True)
class ReadingNoise:
    """The noise of one reading of a stopped robot: the tracker's, in its range and its two angles (a Leica
    AT901-class tracker: about 15 um RMS in 3D at 2 m), and the robot's repeatability in each joint (a SCARA's
    +/-0.01 mm at the tool)."""

    range_std_m: float = 2.5e-6
    range_std_per_m: float = 1.0e-6
    angle_std_rad: float = 5.0e-6
    revolute_std_rad: float = 1.0e-5
    prismatic_std_m: float = 2.0e-6

    def joint_stds(self, joint_types: tuple[str, ...]) -> np.ndarray:
        """(n,) the repeatability of each joint, rad or m."""
        return np.array([self.revolute_std_rad if t == REVOLUTE else self.prismatic_std_m for t in joint_types])

    def covariance(self, model: VectorModel, q: np.ndarray) -> np.ndarray:
        """(K, 3, 3) the covariance of each reading of the target at poses q, tracker frame, m^2."""
        tracker = self.tracker_covariance(model.target_in_tracker(q))
        joints = np.einsum(
            "ij,njk->nik", model.T_tracker_base.rotation.as_matrix(), joint_columns(model, q), optimize=True
        )
        joint_std = self.joint_stds(model.joint_types)
        robot = np.einsum("nik,k,njk->nij", joints, joint_std**2, joints)
        return np.asarray(tracker + robot)

    def tracker_covariance(self, p: np.ndarray) -> np.ndarray:
        """(K, 3, 3) the tracker's part alone, of readings at p (K, 3), tracker frame, m^2: far larger across
        the beam than along it."""
        r = np.linalg.norm(p, axis=1)
        azimuth, elevation = np.arctan2(p[:, 1], p[:, 0]), np.arcsin(p[:, 2] / r)
        along = p / r[:, None]
        across_azimuth = np.column_stack([-np.sin(azimuth), np.cos(azimuth), np.zeros_like(r)])
        across_elevation = np.column_stack(
            [-np.sin(elevation) * np.cos(azimuth), -np.sin(elevation) * np.sin(azimuth), np.cos(elevation)]
        )
        stds = (self.range_std_m + self.range_std_per_m * r, r * np.cos(elevation) * self.angle_std_rad,
                r * self.angle_std_rad)  # fmt: skip
        tracker = sum(
            (std**2)[:, None, None] * np.einsum("ni,nj->nij", u, u)
            for std, u in zip(stds, (along, across_azimuth, across_elevation), strict=True)
        )
        return np.asarray(tracker)
