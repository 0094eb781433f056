"""Warnings on a calibration the data allow but a metrologist would question: implausible figures and
weak geometry, each naming the likely cause and the check to make."""

from __future__ import annotations

import numpy as np

from scara_cpa_ros.identification.identify import Identification
from scara_cpa_ros.identification.sweeps import RevoluteSweep
from scara_cpa_ros.model.vector_model import joint_error_joint, parameter_unit

TRACKER_NOISE_FLOOR_M = 2e-6
"""A laser tracker's reading is never better than a few micrometres: a fit closer than this is suspect."""
DETERMINED_SPAN_RAD = np.deg2rad(45.0)
"""A revolute sweep shorter than this leaves its circle's centre, the joint's axis, poorly determined: on
the paper's arm with a tracker's noise, a 30-degree sweep predicts 0.4-0.5 mm off at worst over the
workspace, a 10-degree one 1.5-4 mm (every method), against 0.03-0.1 mm for the paper's sweeps."""
WEAK_STD = {"m": 0.5e-3, "rad": 1e-3, "1": 1e-3}
"""A parameter's std above this is larger than the defect it is meant to find."""
WEAK_CONDITION = 1e4


def plausibility_warnings(identification: Identification) -> list[str]:
    """One line per doubt, each with its likely cause and what to check or measure."""
    model = identification.model
    warnings = []
    sigma = identification.sigma_m
    if sigma is not None and sigma < TRACKER_NOISE_FLOOR_M:
        warnings.append(
            f"the fit's sigma, {sigma * 1e6:.3f} um, is below a laser tracker's noise floor "
            f"({TRACKER_NOISE_FLOOR_M * 1e6:.0f} um): the points look computed or copied, not measured; "
            "check their origin"
        )
    for k, sweep in sorted(identification.sweeps.items()):
        span = float(np.ptp(sweep.points.q[:, k - 1]))
        if isinstance(sweep, RevoluteSweep) and span < DETERMINED_SPAN_RAD:
            warnings.append(
                f"sweep {k} spans {np.rad2deg(span):.1f} deg of joint {k}, less than the "
                f"{np.rad2deg(DETERMINED_SPAN_RAD):.0f} deg that determine its circle: the {identification.method} "
                "calibration may be a millimetre off away from the sweep; widen the sweep (the paper's span 105 and "
                "130 deg)"
            )
    z1_tracker = model.T_tracker_base.rotation.apply([0.0, 0.0, 1.0])
    if z1_tracker[2] < 0:
        warnings.append(
            f"axis 1 points down in the tracker frame (z1 = {np.round(z1_tracker, 3).tolist()}): the joint values' "
            "sign may be reversed, or the tracker's frame upside down; check the joints' positive direction"
        )
    for name, std in identification.std.items():
        unit = parameter_unit(name) if name in model.parameters else ("rad" if name.startswith("base_r") else "m")
        if std is not None and std > WEAK_STD[unit]:
            joint = joint_error_joint(name) or "".join(c for c in name if c.isdigit()) or "1"  # te1c2: joint 1
            warnings.append(
                f"{name} is poorly determined (std {std:.3g} {unit}, more than the {WEAK_STD[unit]:g} {unit} of a "
                f"defect it should find): measure a wider sweep of joint {joint}, with more poses"
            )
    for finding in identification.lack_of_fit:
        counted = identification.covariance is not None
        fitted = max((order for joint, _, order, value in model.transmission if joint == finding.joint and value),
                     default=0)  # fmt: skip
        warnings.append(finding.warning(model.joint_types[finding.joint - 1], identification.method, counted, fitted))
    condition = identification.condition_number
    if condition is not None and condition > WEAK_CONDITION:
        warnings.append(
            f"the fit is ill-conditioned (condition number {condition:.3g}): its parameters trade against each "
            "other; widen the sweeps and add poses"
        )
    return warnings
