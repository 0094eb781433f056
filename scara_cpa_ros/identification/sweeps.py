"""Checks and fits of the single-joint sweeps: a circle per revolute joint, a line per prismatic one."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import SweepError
from scara_cpa_ros.identification.geometry import Circle, Line, Plane, circle_fit, line_fit, plane_fit
from scara_cpa_ros.model.vector_model import REVOLUTE
from scara_cpa_ros.units import describe_joint_value


@dataclass(frozen=True)
class SweepLimits:
    """What a sweep must satisfy before it is fitted; the defaults suit a laser tracker and a SCARA."""

    min_poses_revolute: int = 5
    min_poses_prismatic: int = 3
    min_span_rad: float = np.deg2rad(10.0)
    min_span_m: float = 0.01
    fixed_joint_tolerance_rad: float = np.deg2rad(0.05)
    fixed_joint_tolerance_m: float = 1e-4
    max_form_deviation_m: float = 1e-3
    """Largest distance of a point to its plane, circle or line before it is called an outlier."""
    max_phase_deviation_m: float = 1e-3
    """Largest disagreement, along the path, between a point's place and its joint value."""
    min_separation_m: float = 1e-6
    """Points of different poses closer than this coincide."""


@dataclass(frozen=True)
class RevoluteSweep:
    """A revolute joint's sweep: its plane and circle, oriented so the joint turns counter-clockwise."""

    joint: int
    points: PointSet
    plane: Plane
    circle: Circle

    @property
    def axis_point(self) -> np.ndarray:
        return self.circle.centre

    @cached_property
    def phase(self) -> np.ndarray:
        """(N,) rad: each point's angle on the circle minus its joint value, less their mean (0 for every
        point of a perfect sweep; -dq offset for a continuous one whose clocks differ)."""
        phase = wrap_angle(self.circle.azimuths - self.points.q[:, self.joint - 1])
        return wrap_angle(phase - circular_mean(phase))

    @property
    def axis_direction(self) -> np.ndarray:
        return self.circle.normal


@dataclass(frozen=True)
class PrismaticSweep:
    """A prismatic joint's sweep: its line, oriented so the joint's value grows along it."""

    joint: int
    points: PointSet
    line: Line

    @property
    def axis_direction(self) -> np.ndarray:
        return self.line.direction

    @cached_property
    def phase(self) -> np.ndarray:
        """(N,) m: each point's place along the line minus its joint value, less their mean."""
        offset = self.line.positions - self.points.q[:, self.joint - 1]
        return np.asarray(offset - offset.mean())


Sweep = RevoluteSweep | PrismaticSweep


def _rows(points: PointSet, mask: np.ndarray, most: int = 5) -> str:
    rows = [str(r) for r in points.rows[mask]]
    return ", ".join(rows[:most]) + (f" and {len(rows) - most} more" if len(rows) > most else "")


def _check_labels(points: PointSet) -> None:
    n = points.n_joints
    bad = (points.sweep < 1) | (points.sweep > n)
    if bad.any():
        raise SweepError(
            f"rows {_rows(points, bad)} have sweep label {points.sweep[bad][0]}, "
            f"but the robot has {n} joints: label each point with the joint (1..{n}) its sweep moves",
            tuple(points.rows[bad]),
        )
    for joint in range(1, n + 1):
        if not (points.sweep == joint).any():
            raise SweepError(f"no sweep for joint {joint}: measure one with only joint {joint} moving (sweep={joint})")


def _check_motion(sweep: PointSet, joint: int, limits: SweepLimits) -> np.ndarray:
    """Checks that only the sweep's joint moved, enough and over enough poses; returns the distinct values."""
    for other in range(1, sweep.n_joints + 1):
        if other == joint:
            continue
        kind = sweep.joint_types[other - 1]
        values = sweep.q[:, other - 1]
        reference = np.median(values)
        tolerance = limits.fixed_joint_tolerance_rad if kind == REVOLUTE else limits.fixed_joint_tolerance_m
        offset = np.abs(values - reference)
        moved = offset > tolerance
        if moved.any():
            raise SweepError(
                f"in sweep {joint}, joint {other} moved by up to {describe_joint_value(np.max(offset), kind)}"
                f" (rows {_rows(sweep, moved)}): a sweep moves only its own joint; check the sweep labels",
                tuple(sweep.rows[moved]),
            )
    kind = sweep.joint_types[joint - 1]
    revolute = kind == REVOLUTE
    values = sweep.q[:, joint - 1]
    distinct = np.unique(values)
    needed = limits.min_poses_revolute if revolute else limits.min_poses_prismatic
    if len(distinct) < needed:
        raise SweepError(
            f"sweep {joint} has {len(distinct)} distinct poses, a {kind} sweep needs at least "
            f"{needed}: measure more poses of joint {joint}"
        )
    span = float(np.ptp(values))
    min_span = limits.min_span_rad if revolute else limits.min_span_m
    if span < min_span:
        raise SweepError(
            f"sweep {joint} spans {describe_joint_value(span, kind)} of joint {joint}, at least "
            f"{describe_joint_value(min_span, kind)} is needed: widen the sweep"
        )
    return values


def _check_spread(sweep: PointSet, joint: int, limits: SweepLimits) -> None:
    spread = float(np.max(np.linalg.norm(sweep.p_tracker - sweep.p_tracker.mean(axis=0), axis=1)))
    if spread < limits.max_form_deviation_m:
        raise SweepError(
            f"the points of sweep {joint} all lie within {spread * 1e3:.4f} mm of each other: joint {joint} did not "
            "move the target, or the target sits on its axis; measure with the target off the axis"
        )


def _check_separation(sweep: PointSet, joint: int, expected_m: np.ndarray, limits: SweepLimits) -> None:
    """Points that coincide though their joint values put them apart (expected_m: where along the path)."""
    # A continuous sweep passes each place again and again: its near pairs are many, and tested at once.
    pairs = cKDTree(sweep.p_tracker).query_pairs(limits.min_separation_m, output_type="ndarray")
    apart = pairs[np.abs(expected_m[pairs[:, 0]] - expected_m[pairs[:, 1]]) > limits.max_phase_deviation_m]
    if len(apart):
        i, j = apart[np.lexsort((apart[:, 1], apart[:, 0]))[0]]  # the first in order, as rows are read
        distance = np.linalg.norm(sweep.p_tracker[i] - sweep.p_tracker[j])
        raise SweepError(
            f"rows {sweep.rows[i]} and {sweep.rows[j]} of sweep {joint} coincide in space "
            f"({distance * 1e6:.3f} um apart) though their joint {joint} values put them "
            f"{abs(expected_m[i] - expected_m[j]) * 1e3:.3f} mm apart: a copied point or a joint that did not move",
            (int(sweep.rows[i]), int(sweep.rows[j])),
        )


def _check_form(sweep: PointSet, joint: int, deviations: np.ndarray, feature: str, limits: SweepLimits) -> None:
    off = np.abs(deviations) > limits.max_form_deviation_m
    if off.any():
        raise SweepError(
            f"rows {_rows(sweep, off)} lie up to {np.max(np.abs(deviations)) * 1e3:.3f} mm off the {feature} of "
            f"sweep {joint} (limit {limits.max_form_deviation_m * 1e3:.3f} mm): a mislabelled point or a "
            "moved joint; remove or relabel them",
            tuple(sweep.rows[off]),
        )


def lag_free(phase: np.ndarray, sweep: PointSet, joint: int) -> np.ndarray:
    """The phase less its part proportional to the joint's speed (a clock offset's, fitted to this sweep
    alone), for a continuous sweep; as it is for a stopped one."""
    if sweep.dq is None or not np.any(sweep.dq[:, joint - 1]):
        return phase
    design = np.column_stack([np.ones(len(phase)), sweep.dq[:, joint - 1]])
    return np.asarray(phase - design @ np.linalg.lstsq(design, phase, rcond=None)[0])


def _path_values(fitted: Sweep) -> np.ndarray:
    """Where along the path each point's joint value puts it (m), its sweep's clock lag added back (the part
    of its phase proportional to the joint's speed): out and back through one place, a continuous sweep's
    readings have joint values 2 x offset x speed apart (4.6 mm at 3.7 ms and 60 deg/s), and two of them that
    coincide by chance are no copied point. The joint values as they are, for a stopped sweep."""
    phase = fitted.phase
    along = fitted.points.q[:, fitted.joint - 1] + phase - lag_free(phase, fitted.points, fitted.joint)
    return np.asarray(along * fitted.circle.radius if isinstance(fitted, RevoluteSweep) else along)


def _check_phase(sweep: Sweep, limits: SweepLimits) -> None:
    """Each point where its joint value puts it, along the path (a clock offset allowed for)."""
    phase = lag_free(sweep.phase, sweep.points, sweep.joint)
    disagreement_m = phase * sweep.circle.radius if isinstance(sweep, RevoluteSweep) else phase
    joint = sweep.joint
    sweep_points = sweep.points
    off = np.abs(disagreement_m) > limits.max_phase_deviation_m
    if off.any():
        raise SweepError(
            f"rows {_rows(sweep_points, off)} of sweep {joint} are up to {np.max(np.abs(disagreement_m)) * 1e3:.3f} "
            f"mm from where their joint {joint} value puts them (limit {limits.max_phase_deviation_m * 1e3:.3f} mm): "
            "a wrong joint value or sweep label; correct or remove them",
            tuple(sweep_points.rows[off]),
        )


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped into (-pi, pi]."""
    return np.angle(np.exp(1j * np.asarray(angle)))


def circular_mean(angles: np.ndarray) -> float:
    return float(np.angle(np.mean(np.exp(1j * angles))))


def _fit_revolute(sweep: PointSet, joint: int, values: np.ndarray, limits: SweepLimits) -> RevoluteSweep:
    plane = plane_fit(sweep.p_tracker)
    circle = circle_fit(sweep.p_tracker, plane)
    # Counter-clockwise about the axis as the joint value grows: the sign of the phase's slope.
    order = np.argsort(values, kind="stable")
    turn = np.unwrap(circle.azimuths[order])
    if np.polyfit(values[order], turn, 1)[0] < 0:
        plane, circle = plane.flipped(), circle.flipped()
    fitted = RevoluteSweep(joint, sweep, plane, circle)
    _check_separation(sweep, joint, _path_values(fitted), limits)
    _check_form(sweep, joint, plane.distances, "plane", limits)
    _check_form(sweep, joint, circle.radial_deviations, "circle", limits)
    _check_phase(fitted, limits)
    return fitted


def _fit_prismatic(sweep: PointSet, joint: int, values: np.ndarray, limits: SweepLimits) -> PrismaticSweep:
    line = line_fit(sweep.p_tracker)
    if np.polyfit(values, line.positions, 1)[0] < 0:
        line = Line(line.point, -line.direction, -line.positions, line.deviations)
    fitted = PrismaticSweep(joint, sweep, line)
    _check_separation(sweep, joint, _path_values(fitted), limits)
    _check_form(sweep, joint, line.deviations, "line", limits)
    _check_phase(fitted, limits)
    return fitted


def check_motion(points: PointSet, limits: SweepLimits | None = None) -> None:
    """What the joint values alone must satisfy (a plan's, before anything is measured): each point labelled
    with a joint, every joint swept, each sweep moving only its joint, over enough distinct poses and span;
    raises SweepError naming the first problem, as fit_sweeps would."""
    limits = limits or SweepLimits()
    _check_labels(points)
    for joint in range(1, points.n_joints + 1):
        _check_motion(points.of_sweep(joint), joint, limits)


def fit_sweeps(points: PointSet, limits: SweepLimits | None = None) -> dict[int, Sweep]:
    """Checks every sweep and fits its feature; raises SweepError naming the first problem found."""
    limits = limits or SweepLimits()
    _check_labels(points)
    fits: dict[int, Sweep] = {}
    for joint in range(1, points.n_joints + 1):
        sweep = points.of_sweep(joint)
        values = _check_motion(sweep, joint, limits)
        _check_spread(sweep, joint, limits)
        if points.joint_types[joint - 1] == REVOLUTE:
            fits[joint] = _fit_revolute(sweep, joint, values, limits)
        else:
            fits[joint] = _fit_prismatic(sweep, joint, values, limits)
    return fits
