"""Units: what a person may type (deg or rad, mm or m) and what a person reads (deg and mm)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from scara_cpa_ros.model.vector_model import REVOLUTE

ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
"""Angle units a file may use, each as its size in rad."""
LENGTH_UNITS = {"mm": 1e-3, "m": 1.0}
"""Length units a file may use, each as its size in m."""

PARAMETER_UNITS = {"m": LENGTH_UNITS, "rad": ANGLE_UNITS, "1": {"1": 1.0}}
"""SI unit of a model parameter -> the units a calibration file may give it in, each as its size in SI."""
PARAMETER_LIMITS = {"m": 10.0, "rad": math.pi, "1": 1.0}
"""The largest a SCARA's parameter can be, per SI unit: a 10 m link is a unit slip, not a robot."""
PARAMETER_DISPLAY = {"m": ("mm", 1e3), "rad": ("rad", 1.0), "1": ("-", 1.0), "s": ("ms", 1e3)}
"""SI unit of a model parameter -> the unit a table shows it in, and the factor to it."""


def joint_unit(joint_type: str) -> str:
    """The unit a person reads a joint's value in: deg for a revolute joint, mm for a prismatic one."""
    return "deg" if joint_type == REVOLUTE else "mm"


def display_scales(joint_types: Sequence[str]) -> np.ndarray:
    """Per joint, the factor from SI (rad, m) to its display unit (deg, mm)."""
    return np.array([1.0 / (ANGLE_UNITS if t == REVOLUTE else LENGTH_UNITS)[joint_unit(t)] for t in joint_types])


def describe_joint_value(value: float, joint_type: str) -> str:
    """A joint value (SI) as a person reads it, e.g. '5.000 deg' or '0.120 mm'."""
    return f"{value * display_scales([joint_type])[0]:.3f} {joint_unit(joint_type)}"
