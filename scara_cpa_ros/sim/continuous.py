"""A simulated continuous campaign: each sweep's joint moving at constant speed both ways while the tracker
streams, its clock offset from the robot's."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.sequencing.plan import STREAM_RATE_HZ, ContinuousSweep, continuous_poses, readings_one_way
from scara_cpa_ros.sim.instruments import RobotRepeatability, TrackerNoise
from scara_cpa_ros.sim.joint_errors import JointErrors


def simulate_continuous(
    truth: VectorModel,
    sweeps: Sequence[ContinuousSweep],
    rng: np.random.Generator,
    rate_hz: float = STREAM_RATE_HZ,
    time_offset_s: float = 0.0,
    tracker: TrackerNoise | None = None,
    robot: RobotRepeatability | None = None,
    joint_errors: JointErrors | None = None,
) -> PointSet:
    """The readings of the constant-speed part of each sweep, both ways, tied to the joint values and
    speeds at each reading's stamp as the robot's clock gives them; the tracker's clock runs
    `time_offset_s` ahead, so each reading is of the target at q(stamp - offset).

    As scara_sim's joints (sim.motion): the swept joint, in motion, is where its encoder says; each joint
    held still goes from the error it came to rest with before the sweep to the one it rests with after,
    one draw of the robot's repeatability each, shared by every reading of the sweep.

    With `joint_errors`, the target moves with each joint's output side: the swept joint's lost motion taken
    up from `low` out and from `high` back (its ramps left out: more of the take-up seen), a held joint's as
    its approach from below left it."""
    tracker = tracker or TrackerNoise()
    robot = robot or RobotRepeatability()
    labels, q, speeds = continuous_poses(sweeps, rate_hz)
    reached = q - speeds * time_offset_s
    lag = np.zeros_like(q)
    first = 0
    for sweep in sweeps:  # continuous_poses gives each sweep's rows in turn, out then back
        rows = slice(first, first + 2 * readings_one_way(sweep, rate_hz))
        first = rows.stop
        done = np.linspace(0.0, 1.0, rows.stop - rows.start)[:, None]
        before, after = (robot.reached(np.zeros(q.shape[1]), truth.joint_types, rng) for _ in range(2))
        held = np.arange(q.shape[1]) != sweep.joint - 1
        reached[rows] += held * (before + (3 * done**2 - 2 * done**3) * (after - before))
        if joint_errors is not None:
            for k, error in enumerate(joint_errors.joints):
                if k != sweep.joint - 1:
                    lag[rows, k] = error.lost_motion
                    continue
                out = speeds[rows, k] > 0
                lag[rows, k] = np.where(out, error.after(-error.lost_motion, reached[rows, k] - sweep.low),
                                        error.after(error.lost_motion, reached[rows, k] - sweep.high))  # fmt: skip
    if joint_errors is not None:
        reached = joint_errors.output(reached, lag)
    readings = tracker.measure(truth.target_in_tracker(reached), np.zeros(len(q), dtype=bool), rng)
    return PointSet.from_arrays(labels, q, readings, truth.joint_types, dq=speeds)
