"""The poses a drift check measures: across the joint ranges, where the prediction is most sensitive to the
calibration's parameters (a greedy D-optimal choice)."""

from __future__ import annotations

import numpy as np

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.identification.uncertainty import component_unit, position_jacobian
from scara_cpa_ros.planning.observability import check_poses
from scara_cpa_ros.robot import RobotDescription

POSES = 8
MAX_POSES = 200
CANDIDATES = 2000
MIN_SPACING_RAD = 0.2
"""Two chosen poses differ by at least this in some revolute joint (or 20 mm in a prismatic one): a check
spread over the working range, not eight readings of one corner."""


def drift_poses(document: CalibrationDocument, robot: RobotDescription, count: int = POSES) -> np.ndarray:
    """(count, n) poses within the joint limits. Each added pose is the one whose sensitivity (the target's
    derivative by every parameter and base component, an angle's scaled by the arm's reach so that it reads
    as a length) adds most to the information of those chosen: det(sum J'J)."""
    if not 1 <= count <= MAX_POSES:
        raise ScaraCpaError(f"--poses {count}: give 1 to {MAX_POSES} poses")
    if document.covariance is None:
        raise ScaraCpaError("the calibration has no covariance: a drift check needs a vector-model calibration")
    names = document.covariance.names
    reach = sum(v for name, v in document.model.parameters.items() if name.startswith("a"))
    scale = np.array([1.0 if component_unit(name) == "m" else reach for name in names])
    candidates = check_poses(robot, CANDIDATES, seed=0)
    J = position_jacobian(document.model, names, candidates, "tracker") * scale
    spacing = np.array([MIN_SPACING_RAD if j.type == "revolute" else 0.02 for j in robot.joints])
    information = 1e-12 * np.eye(len(names))
    chosen: list[int] = []
    free = np.ones(len(candidates), dtype=bool)
    for _ in range(count):
        if not free.any():
            free[:] = True  # more poses asked for than fit apart: spacing yields
            free[chosen] = False
        # det(M + J_i'J_i) = det(M) det(I + J_i M^-1 J_i'): the pose of the largest second factor.
        inverse = np.linalg.inv(information)
        gains = np.linalg.det(np.eye(3) + np.einsum("nik,kl,njl->nij", J, inverse, J, optimize=True))
        best = int(np.argmax(np.where(free, gains, -np.inf)))
        chosen.append(best)
        information = information + J[best].T @ J[best]
        free &= np.any(np.abs(candidates - candidates[best]) >= spacing, axis=1)
    return np.asarray(candidates[chosen])
