"""The geometry a viewer draws of an identification: each sweep's fitted feature, each joint's axis (no ROS)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from scara_cpa_ros.identification.sweeps import RevoluteSweep, Sweep
from scara_cpa_ros.model.vector_model import VectorModel

RING_SEGMENTS = 96
AXIS_ARROW_LENGTH_M = 0.3


@dataclass(frozen=True)
class JointAxis:
    """Joint k's frame R_k at q = 0, in the tracker frame: its origin O_k on the axis, its z the axis."""

    p_tracker: np.ndarray
    """(3,) O_k, m."""
    R_tracker_joint: Rotation

    @property
    def arrow_tip_tracker(self) -> np.ndarray:
        """(3,) where an arrow of AXIS_ARROW_LENGTH_M along the axis from O_k ends."""
        return self.p_tracker + AXIS_ARROW_LENGTH_M * np.asarray(self.R_tracker_joint.apply([0.0, 0.0, 1.0]))


def feature_polyline(sweep: Sweep) -> np.ndarray:
    """(K, 3) tracker-frame points: a closed ring along a revolute sweep's circle, or the two ends
    of a prismatic sweep's line over its measured span."""
    if isinstance(sweep, RevoluteSweep):
        circle = sweep.circle
        v = np.cross(circle.normal, circle.u)
        angles = np.linspace(0.0, 2.0 * np.pi, RING_SEGMENTS + 1)
        return np.asarray(
            circle.centre + circle.radius * (np.outer(np.cos(angles), circle.u) + np.outer(np.sin(angles), v))
        )
    line = sweep.line
    return np.array([line.point + s * line.direction for s in (line.positions.min(), line.positions.max())])


def joint_axes(model: VectorModel) -> list[JointAxis]:
    """Every joint's frame at q = 0, in the tracker frame."""
    frames = model.frames(np.zeros((1, model.n_joints)))
    return [
        JointAxis(model.T_tracker_base.apply(p[0]), model.T_tracker_base.rotation * Rotation.from_matrix(R[0]))
        for p, R in zip(frames.p_base_joint, frames.R_base_joint, strict=True)
    ]
