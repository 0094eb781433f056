"""A simulated continuous campaign: each sweep's joint moving at constant speed both ways while the tracker
streams, its clock offset from the robot's."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.sequencing.plan import STREAM_RATE_HZ, ContinuousSweep, continuous_poses
from scara_cpa_ros.sim.instruments import RobotRepeatability, TrackerNoise


def simulate_continuous(
    truth: VectorModel,
    sweeps: Sequence[ContinuousSweep],
    rng: np.random.Generator,
    rate_hz: float = STREAM_RATE_HZ,
    time_offset_s: float = 0.0,
    tracker: TrackerNoise | None = None,
    robot: RobotRepeatability | None = None,
) -> PointSet:
    """The readings of the constant-speed part of each sweep, both ways, tied to the joint values and
    speeds at each reading's stamp as the robot's clock gives them; the tracker's clock runs
    `time_offset_s` ahead, so each reading is of the target at q(stamp - offset)."""
    tracker = tracker or TrackerNoise()
    robot = robot or RobotRepeatability()
    labels, q, speeds = continuous_poses(sweeps, rate_hz)
    reached = robot.reached(q - speeds * time_offset_s, truth.joint_types, rng)
    readings = tracker.measure(truth.target_in_tracker(reached), np.zeros(len(q), dtype=bool), rng)
    return PointSet.from_arrays(labels, q, readings, truth.joint_types, dq=speeds)
