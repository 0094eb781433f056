"""The size of a SCARA and a tracker's reach: the one rule by which every reader of a geometry (a calibration,
a robot description, the simulator's parameters, an identification's result) refuses one no cell has."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from scara_cpa_ros.model.vector_model import REVOLUTE, parameter_unit
from scara_cpa_ros.units import PARAMETER_LIMITS

MAX_BASE_DISTANCE_M = 200.0
"""Farther from the tracker than a laser tracker measures."""
SCARA_LINK_M = (0.05, 2.0)
"""The length of a SCARA's arm links (a_k of every revolute joint but the last): from a desktop arm's to
the largest industrial one's. A link outside it is a unit slip (inches read as mm, mm as m)."""


def geometry_problem(parameters: Mapping[str, float], joint_types: Sequence[str]) -> str | None:
    """What makes these vector-model parameters (SI) no SCARA's, in a phrase naming the parameter and the
    check to make; None for a SCARA's geometry.

    Every parameter is finite and within PARAMETER_LIMITS; each a_k of a revolute joint, a distance
    between its axis and the next element, is not negative and at most a link's length; and each arm
    link (a revolute joint's a_k, but the last one's: the target's offset from its axis) is of a link's
    length at least.
    """
    for name, value in parameters.items():
        unit = parameter_unit(name)
        if not math.isfinite(value):
            return f"{name} is {value}, not a number: give its value in {unit}"
        if abs(value) > PARAMETER_LIMITS[unit]:
            return (f"{name} is {value:g} {unit}, more than a SCARA has ({PARAMETER_LIMITS[unit]:g} {unit}): "
                    "check its value and unit (SI)")  # fmt: skip
        if name.startswith("take_up") and value < 0:
            return f"{name} is {value:g} {unit}: a take-up travel is not negative"
    low, high = SCARA_LINK_M
    revolute = [k for k, kind in enumerate(joint_types, start=1) if kind == REVOLUTE]
    for k in revolute:
        a = parameters.get(f"a{k}")
        if a is None:
            continue
        if a < 0:
            return (f"a{k} is {a * 1e3:.3f} mm: a distance from axis {k} is not negative (a point identified "
                    f"across the axis gives a{k} > 0 and dtheta{k} turned by 180 deg)")  # fmt: skip
        least = low if k != revolute[-1] else 0.0
        if not least <= a <= high:
            return (f"a{k} is {a * 1e3:.3f} mm, outside a SCARA's links ({least * 1e3:.0f} to {high * 1e3:.0f} mm): "
                    "check the unit of the coordinates (x_mm or x_m), of the joint values and of the file")  # fmt: skip
    return None


def base_problem(translation_m: Sequence[float]) -> str | None:
    """What makes the base frame's origin in the tracker frame no cell's (not finite, or beyond a
    tracker's reach); None for a cell's."""
    distance = math.sqrt(sum(v * v for v in translation_m))
    if not math.isfinite(distance):
        return "the base frame's translation is not finite"
    if distance > MAX_BASE_DISTANCE_M:
        return (f"the base frame is {distance:g} m from the tracker, beyond a tracker's range "
                f"({MAX_BASE_DISTANCE_M:g} m): its translation is in m")  # fmt: skip
    return None
