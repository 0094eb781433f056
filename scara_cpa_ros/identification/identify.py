"""Identification of a robot from its sweeps by one of four methods: vector (default), cpa, dh1, dh2."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import IdentifiabilityError, ScaraCpaError
from scara_cpa_ros.identification.adjustment import GAUGE_FIXED, Adjustment, adjust, vector_free
from scara_cpa_ros.identification.cpa import CpaResult, absorb_dtheta1, cpa
from scara_cpa_ros.identification.lack_of_fit import LackOfFit, counted, lack_of_fit
from scara_cpa_ros.identification.residuals import JointForm, Residuals, joint_forms, residuals
from scara_cpa_ros.identification.reversal_test import estimate_take_up, reversal_tested
from scara_cpa_ros.identification.sweeps import Sweep, SweepLimits
from scara_cpa_ros.identification.time_offset import check_plausible_offset
from scara_cpa_ros.identification.tracker_residuals import BASE_COMPONENTS, TIME_OFFSET
from scara_cpa_ros.identification.uncertainty import ParameterCovariance
from scara_cpa_ros.model.vector_model import (
    REVOLUTE,
    VectorModel,
    is_joint_error_name,
    joint_error_joint,
    parameter_names,
)
from scara_cpa_ros.robot.scara_size import geometry_problem

_CPA_NOTES = (
    "dtheta1 = 0 by convention: x1 is x1' at q1 = 0 (paper, section 5).",
    "O1 is the centre of the joint-1 circle.",
    "d{n}: signed distance along axis {n} from where it crosses the previous joint's plane to the centre of "
    "the joint-{r} circle (eq. 13).",
    "dtheta{r}: mean over the joint-{r} sweep of the angle, about axis {r} from x{r}, of each projected point "
    "minus its q{r}; the paper takes this angle at the pose q{r} = 0 alone.",
)
WEIGHTED_NOTE = (
    "each reading weighted by the covariance its tracker states (generalized least squares); "
    "fit.sigma is of the residuals in metres all the same"
)
_NOTES = {
    "cpa": _CPA_NOTES,
    "vector": (
        "cpa, then least squares over all points of every parameter but the two gauge freedoms: dtheta1 = 0 "
        "(x1 is x1' at q1 = 0) and O1 held in the plane of the joint-1 circle; d{n} and dtheta{r} are the "
        "least-squares values.",
        "std: from the Jacobian and the residual variance at the solution.",
    ),
    "dh1": (
        "DH first order (paper, section 6.1): base frame, link lengths a and offset d{n} from cpa; axes "
        "parallel (I = J = 0) and no joint offsets (dtheta = 0). This reproduces the paper's Table 4 and its "
        "residuals.",
    ),
    "dh2": (
        "DH first and second order (paper, section 6.2): z1 and O1 from cpa; I = 0 (J is the DH dalpha); x1 "
        "(as dtheta1), a, d, dtheta and J by least squares on the points of sweeps 2 to {n}; x1 is then put "
        "in the base frame (dtheta1 = 0).",
    ),
}


@dataclass(frozen=True)
class Identification:
    method: str
    model: VectorModel
    std: dict[str, float | None]
    """Per model parameter and base component: its std, 0 where fixed by the model's definition,
    None where the method gives none (a geometric construction)."""
    sigma_m: float | None
    condition_number: float | None
    residuals: Residuals
    forms: dict[int, JointForm]
    notes: tuple[str, ...]
    sweeps: dict[int, Sweep]
    """The fitted plane and circle (or line) of each sweep."""
    covariance: ParameterCovariance | None = None
    """The free parameters' and base components' joint covariance, where the method gives it whole (vector);
    the time offset's part left out (its marginal is what a prediction of a pose needs)."""
    time_offset_s: float | None = None
    """For a continuous campaign's points: the tracker's clock minus the robot's (TIME_OFFSET); None for a
    stopped robot's."""
    time_offset_std_s: float | None = None
    """Its std, where the method fits it (vector)."""
    lack_of_fit: tuple[LackOfFit, ...] = ()
    """The joints whose sweeps the model leaves structure in beyond the noise and the stated uncertainty; each
    one's structure is counted in `covariance` and `std` as an unknown offset of the joint's zero."""


def _std(adjustment: Adjustment | None, fixed: set[str], names: list[str]) -> dict[str, float | None]:
    std: dict[str, float | None] = {}
    for name in names:
        if adjustment is not None and name in adjustment.std:
            std[name] = adjustment.std[name]
        else:
            std[name] = 0.0 if name in fixed else None
    return std


def _covariance(adjustment: Adjustment | None) -> ParameterCovariance | None:
    if adjustment is None or adjustment.covariance is None:
        return None
    kept = [i for i, name in enumerate(adjustment.names) if name != TIME_OFFSET]
    names = tuple(adjustment.names[i] for i in kept)
    return ParameterCovariance(names, adjustment.covariance[np.ix_(kept, kept)])


def vector_adjustment(construction: CpaResult, points: PointSet, joint_errors: int = 0, lost_motion: bool = True,
                      shared_errors: bool = True, take_up: bool = True) -> Adjustment:  # fmt: skip
    """The vector model's adjustment started from the construction, with the time offset free for a
    continuous campaign's points (started where the construction found it), and each revolute joint's
    transmission error up to the order `joint_errors` (0: none; started at 0) with, for continuous points and
    unless `lost_motion` is false, its lost motion, and, unless `take_up` is false, its take-up travel where
    the points hold a reversal test of the joint (reversal_tested) that tells it from a step (3 of its stds).
    `shared_errors`: as adjust's."""
    offset = construction.time_offset_s
    free = vector_free(points.joint_types, continuous=offset is not None, order=joint_errors)
    if not lost_motion:
        free = [n for n in free if not n.startswith("lm")]
    lost_motion = any(n.startswith("lm") for n in free)
    if lost_motion:
        check_two_speeds(points)
    offset_s = 0.0 if offset is None else offset
    estimates = {k: estimate_take_up(construction.model, points, k)
                 for k in (reversal_tested(points) if lost_motion and take_up else ())}  # fmt: skip
    # The joints whose test's stops alone tell the take-up from a step, started where they put it.
    told = {k: e for k, e in estimates.items() if e is not None and e.take_up >= TOLD_STDS * e.take_up_std}
    start = construction.model.with_joint_errors(joint_errors, lost_motion, tuple(told))
    start = start.with_parameters(**{f"lm{k}": e.lost_motion for k, e in told.items()},
                                  **{f"take_up{k}": e.take_up for k, e in told.items()})  # fmt: skip
    tested = tuple(told)
    while tested:
        try:
            fit = adjust(start, points, [*free, *(f"take_up{k}" for k in tested)], offset_s, shared_errors)
        except IdentifiabilityError:
            break  # a take-up gone to a step, its column with it
        kept = tuple(k for k in tested if _take_up_told(fit, k))
        if kept == tested:
            return _positive_take_up(fit)
        # What the whole fit cannot tell from a step is one; the rest is fitted again from this solution.
        start, offset_s = _without_take_up(fit.model, set(tested) - set(kept)), fit.time_offset_s or offset_s
        tested = kept
    return adjust(_without_take_up(start, None), points, free, offset_s, shared_errors)


TOLD_STDS = 3.0
"""A take-up travel is fitted where it comes out at this many of its stds at least (else a step at the reversal)."""


def _without_take_up(model: VectorModel, joints: set[int] | None) -> VectorModel:
    """The model without the take-up travels of `joints` (None: of every joint): their lost motion a step."""
    kept = {n: v for n, v in model.parameters.items()
            if not (n.startswith("take_up") and (joints is None or joint_error_joint(n) in joints))}  # fmt: skip
    return VectorModel(model.joint_types, kept, model.T_tracker_base)


def _positive_take_up(fit: Adjustment) -> Adjustment:
    """The fit with each take-up travel as the model takes it, its magnitude (its covariance's signs with it)."""
    flips = {n for n, v in fit.model.parameters.items() if n.startswith("take_up") and v < 0}
    if not flips:
        return fit
    sign = np.array([-1.0 if n in flips else 1.0 for n in fit.names])
    model = fit.model.with_parameters(**{n: -fit.model.parameters[n] for n in flips})
    covariance = None if fit.covariance is None else fit.covariance * np.outer(sign, sign)
    return replace(fit, model=model, covariance=covariance)


def _take_up_told(fit: Adjustment, joint: int) -> bool:
    """Whether the fit tells joint's take-up travel from a step: its value is TOLD_STDS of its stds at least."""
    name = f"take_up{joint}"
    return abs(fit.model.parameters[name]) >= TOLD_STDS * fit.std[name]


def check_identified(method: str, time_offset_s: float | None, model: VectorModel) -> None:
    """Refuses (a ScaraCpaError) a fit whose clock offset no tracker has, or whose geometry is no SCARA's."""
    if time_offset_s is not None:
        check_plausible_offset(time_offset_s, f"the {method} model's fit")
    problem = geometry_problem(model.parameters, model.joint_types)
    if problem:
        raise ScaraCpaError(f"the {method} model identified is no SCARA's: {problem}")


def two_speeds(speeds: np.ndarray) -> bool:
    """Whether a joint's sweep speeds (SI, any sign) hold two speeds, 1 % apart at least."""
    speeds = np.abs(np.asarray(speeds, dtype=float))
    return bool(len(speeds) and speeds.max() > 1.01 * speeds.min())


def swept_at_two_speeds(points: PointSet) -> bool:
    """Whether some joint of these continuous points is swept at two speeds."""
    assert points.dq is not None
    return any(two_speeds(points.dq[points.dq[:, k] != 0, k]) for k in range(points.n_joints))


def check_two_speeds(points: PointSet) -> None:
    """Refuses (IdentifiabilityError) continuous points from which lost motion and the clock offset cannot be
    told apart: at one speed both shift a joint's readings by a constant each way, and only the offset's
    grows with the speed, so some joint must be swept at two speeds."""
    if swept_at_two_speeds(points):
        return
    raise IdentifiabilityError(
        "lost motion and the tracker's clock offset cannot be told apart: every joint is swept at one speed (each "
        "shifts the readings each way alike); sweep a joint at two speeds (scara_cpa_ros/config/"
        "paper_joint_errors_plan.yaml), or identify with --joint-errors none"
    )


@dataclass(frozen=True)
class _Fit:
    model: VectorModel
    adjustment: Adjustment | None
    fixed: set[str]
    """Parameters and base components held by the method's definition (std 0)."""
    time_offset_s: float | None
    """Where the method puts the clock offset of a continuous campaign (None for a stopped robot's)."""


def _cpa(construction: CpaResult, _points: PointSet, _vector: Adjustment | None, _errors: tuple[int, bool]) -> _Fit:
    return _Fit(construction.model, None, {"dtheta1"}, construction.time_offset_s)


def _vector(construction: CpaResult, points: PointSet, vector: Adjustment | None, errors: tuple[int, bool]) -> _Fit:
    adjustment = vector or vector_adjustment(construction, points, *errors)
    return _Fit(adjustment.model, adjustment, {"dtheta1", *GAUGE_FIXED}, adjustment.time_offset_s)


def _dh1(construction: CpaResult, points: PointSet, _vector: Adjustment | None, _errors: tuple[int, bool]) -> _Fit:
    fixed = {x for x in parameter_names(points.joint_types) if x[0] in "IJ" or x.startswith("dtheta")}
    model = construction.model.with_parameters(**dict.fromkeys(fixed, 0.0))
    return _Fit(model, None, fixed, construction.time_offset_s)


def _dh2(construction: CpaResult, points: PointSet, _vector: Adjustment | None, _errors: tuple[int, bool]) -> _Fit:
    model_names = parameter_names(points.joint_types)
    axes = {x for x in model_names if x[0] == "I"}
    restricted = construction.model.with_parameters(**dict.fromkeys(axes, 0.0))
    offset = construction.time_offset_s or 0.0
    adjustment = adjust(restricted, points.select(points.sweep >= 2), [x for x in model_names if x not in axes],
                        offset)  # fmt: skip
    model = absorb_dtheta1(adjustment.model)
    # x1 now carries the fitted dtheta1: its uncertainty is that of the base frame's turn about z1.
    adjustment = Adjustment(
        model,
        {**adjustment.std, "base_rz": adjustment.std["dtheta1"], "dtheta1": 0.0},
        adjustment.sigma_m,
        adjustment.condition_number,
        adjustment.dof,
    )
    fixed = axes | (set(BASE_COMPONENTS) - {"base_rz"}) | {"dtheta1"}
    return _Fit(model, adjustment, fixed, construction.time_offset_s)


STEP_NOTE = (
    "take_up{k} not fitted: the reversal test of joint {k} does not tell its lost motion's take-up travel from a "
    "step (3 of its stds), so the lost motion goes from one side to the other at each reversal; measure more stops "
    "after short travels from a reversal to tell it"
)
COUNTED_NOTE = (
    "lack of fit counted: {count} joint-error terms ({first} ... {last}) not fitted, 0, each of std the largest "
    "structure left, and the fitted parameters' covariance with them, so that u covers what the model leaves"
)


_Method = Callable[[CpaResult, PointSet, Adjustment | None, tuple[int, bool]], _Fit]
_METHODS: dict[str, _Method] = {"vector": _vector, "cpa": _cpa, "dh1": _dh1, "dh2": _dh2}
METHODS = tuple(_METHODS)


def identify(
    points: PointSet,
    method: str = "vector",
    limits: SweepLimits | None = None,
    construction: CpaResult | None = None,
    vector: Adjustment | None = None,
    joint_errors: int = 0,
    lost_motion: bool = True,
) -> Identification:
    """Identifies the model named by `method` from the points; raises a ScaraCpaError on unusable data.

    construction, vector: the points' CPA and vector adjustment when they were already computed.
    joint_errors: the highest order of each revolute joint's transmission error the vector model fits (0: none);
    with it, continuous points' lost motion too, unless `lost_motion` is false.
    """
    if method not in _METHODS:
        raise ScaraCpaError(f"unknown model {method!r}: choose one of {', '.join(METHODS)}")
    if joint_errors and method != "vector":
        raise ScaraCpaError(f"the {method} model fits no joint errors: give --joint-errors none, or --method vector")
    construction = construction or cpa(points, limits)
    fit = _METHODS[method](construction, points, vector, (joint_errors, lost_motion))
    check_identified(method, fit.time_offset_s, fit.model)
    revolute_joints = [k for k, kind in enumerate(points.joint_types, start=1) if kind == REVOLUTE]
    notes = tuple(note.format(n=points.n_joints, r=revolute_joints[-1]) for note in _NOTES[method])
    if fit.adjustment is not None and fit.adjustment.weighted:
        notes += (WEIGHTED_NOTE,)
    lost = {joint_error_joint(n) for n in fit.model.parameters if n.startswith("lm")}
    notes += tuple(STEP_NOTE.format(k=k) for k in reversal_tested(points)
                   if k in lost and f"take_up{k}" not in fit.model.parameters)  # fmt: skip
    terms = [n for n in fit.model.parameters if is_joint_error_name(n)]
    all_names = [*parameter_names(points.joint_types), *BASE_COMPONENTS, *terms]
    std = _std(fit.adjustment, fit.fixed, all_names)
    covariance = _covariance(fit.adjustment) if method == "vector" else None
    at_offset = points.at_time_offset(fit.time_offset_s or 0.0)
    findings = lack_of_fit(fit.model, at_offset, covariance)
    # The vector adjustment's residuals are its model's at these points: the same values, not made again.
    adjusted = fit.adjustment.residuals_m if method == "vector" and fit.adjustment else None
    model = fit.model
    if covariance is not None and findings:
        assert fit.adjustment is not None  # a covariance is the vector adjustment's
        model, covariance = counted(fit.adjustment, at_offset, findings)
        unfitted = sorted(set(model.parameters) - set(fit.model.parameters))
        if unfitted:
            notes += (COUNTED_NOTE.format(first=unfitted[0], last=unfitted[-1], count=len(unfitted)),)
        std |= covariance.std()
    return Identification(
        method=method,
        model=model,
        std=std,
        sigma_m=fit.adjustment.sigma_m if fit.adjustment else None,
        condition_number=fit.adjustment.condition_number if fit.adjustment else None,
        residuals=residuals(fit.model, at_offset, adjusted),
        forms=joint_forms(construction.sweeps),
        notes=notes,
        sweeps=construction.sweeps,
        covariance=covariance,
        time_offset_s=fit.time_offset_s,
        time_offset_std_s=fit.adjustment.std.get(TIME_OFFSET) if fit.adjustment else None,
        lack_of_fit=findings,
    )
