"""The pose test's figures from its measured stops: AP, RP, overshoot and stabilisation time before and after."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.model.joint_correction import height_offset
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.verification.document import ApproachRecord, PassFigures, PositionFigures, VerificationDocument
from scara_cpa_ros.verification.iso9283 import pose_characteristics, stabilisation
from scara_cpa_ros.verification.procedure import DEFAULT_BAND_M, PASSES, REPORTED, STANDARD, STREAM_CYCLES, PoseTest


def attained_in_base(identified: VectorModel, nominal: VectorModel, p_tracker: np.ndarray) -> np.ndarray:
    """(n, 3) tracker readings in the identified base frame, heights shifted by the nominal minus the
    identified d_n (the height of the base origin is a convention), so that they compare with the
    positions commanded on the nominal robot."""
    p_base = identified.T_tracker_base.inv().apply(np.reshape(p_tracker, (-1, 3))).reshape(-1, 3)
    return np.asarray(p_base + np.array([0.0, 0.0, height_offset(identified, nominal)]))


@dataclass(frozen=True)
class Approach:
    """One measured stop of the test: where the robot stood, and the continuous record of how it got there."""

    pass_name: str
    stop: int
    command_ns: int
    reading_ns: int
    p_base: np.ndarray
    """(3,) the reading at the stop, in the base frame, m."""
    stream_t_s: np.ndarray
    """(m,) robot seconds since the command, of each continuous reading of the approach."""
    stream_p_base: np.ndarray
    """(m, 3) those readings in the base frame, m."""


def _mm(value_m: float) -> float:
    return round(value_m * 1e3, 6)


def _pass_figures(test: PoseTest, approaches: list[Approach], position: int, dims: int, band_m: float) -> PassFigures:
    cycles = [a for a in approaches if test.stop(a.stop)[1] == position and test.stop(a.stop)[0] > 0]
    commanded = test.positions.p_base[position]
    attained = np.array([a.p_base for a in cycles]).reshape(-1, 3)
    figures = pose_characteristics(commanded[:dims], attained[:, :dims])
    overshoots, times, unsettled = [], [], 0
    for a in cycles:
        if not test.streamed(a.stop) or len(a.stream_t_s) == 0:
            continue
        try:
            settled = stabilisation(a.stream_t_s, a.stream_p_base[:, :dims], a.p_base[:dims], band_m)
        except ValueError:
            unsettled += 1
            continue
        overshoots.append(settled.overshoot_m)
        times.append(settled.time_s)
    return PassFigures(
        _mm(figures.ap_m),
        _mm(figures.rp_m),
        _mm(float(np.mean(overshoots))) if overshoots else None,
        round(float(np.mean(times)), 6) if times else None,
        tuple(float(v) for v in figures.barycentre),
        tuple(tuple(float(v) for v in p) for p in attained),
        len(overshoots),
        unsettled,
        _mm(float(attained[:, 2].mean() - commanded[2])) if dims == 2 else None,
    )


def evaluate(
    test: PoseTest,
    approaches: Sequence[Approach],
    planar: bool,
    band_m: float = DEFAULT_BAND_M,
    robot: str = "",
    time_scale: float = 1.0,
) -> VerificationDocument:
    """The verification document: per position, AP, RP, overshoot and stabilisation time before
    (`nominal` pass) and after (`compensated`); AP and RP in the base plane for a `planar` arm."""
    dims = 2 if planar else 3
    positions = []
    for k, name in enumerate(test.positions.names):
        reported: dict[str, PassFigures | None] = {}
        for pass_name in PASSES:
            done = [a for a in approaches if a.pass_name == pass_name]
            reported[REPORTED[pass_name]] = _pass_figures(test, done, k, dims, band_m) if done else None
        commanded = tuple(float(v) for v in test.positions.p_base[k])
        positions.append(PositionFigures(name, commanded, reported["before"], reported["after"]))
    records = tuple(
        ApproachRecord(a.pass_name, test.positions.names[test.stop(a.stop)[1]], test.stop(a.stop)[0], a.command_ns,
                       a.reading_ns)
        for a in approaches
    )  # fmt: skip
    return VerificationDocument(
        STANDARD, test.cycles, min(STREAM_CYCLES, test.cycles), band_m * 1e3, "xy" if planar else "xyz",
        tuple(positions), records, robot, time_scale,
    )  # fmt: skip
