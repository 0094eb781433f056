"""What the ISO 9283 pose test should find on the simulator: its repeatability seen through the tracker's noise."""

from __future__ import annotations

import numpy as np

from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.sim.instruments import RobotRepeatability, TrackerNoise
from scara_cpa_ros.verification.iso9283 import pose_repeatability


def simulated_repeatability(
    truth: VectorModel,
    q: np.ndarray,
    cycles: int,
    planar: bool,
    rng: np.random.Generator,
    repeatability: RobotRepeatability | None = None,
    noise: TrackerNoise | None = None,
    trials: int = 400,
) -> np.ndarray:
    """(trials, positions) RP, m, of `trials` pose tests of `cycles` cycles at the joint values q (positions, n)
    on the simulated robot `truth`: each stop where its repeatability leaves the joints, read by the tracker.
    RP is a statistic of few cycles: its spread over the trials is the uncertainty of one test's figure.
    By default the simulators' own repeatability and noise."""
    repeatability = repeatability or RobotRepeatability()
    noise = noise or TrackerNoise()
    dims = 2 if planar else 3
    T_base_tracker = truth.T_tracker_base.inv()
    out = np.empty((trials, len(q)))
    for k, q_k in enumerate(np.asarray(q, float)):
        reached = repeatability.reached(np.tile(q_k, (trials * cycles, 1)), truth.joint_types, rng)
        p_tracker = truth.target_in_tracker(reached)
        read = noise.measure(p_tracker, np.zeros(len(p_tracker), dtype=bool), rng)
        out[:, k] = pose_repeatability(T_base_tracker.apply(read).reshape(trials, cycles, 3)[:, :, :dims])
    return out
